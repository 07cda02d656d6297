#pragma once
// Grid search over hidden layers x neurons x learning rate, configurations trained in parallel.
// Each configuration trains on one thread from a seed derived from (seed, configuration index) and
// all share one validation split, so the outcome does not depend on the number of threads.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "datethin/learning/mlp.hpp"

namespace datethin::learning {

struct GridSpec {
  std::string name;
  std::vector<int> hidden_layers;
  std::vector<int> neurons;
  std::vector<float> learning_rates;

  /// All combinations, layers outermost, learning rate innermost (the index used for seeds).
  [[nodiscard]] std::vector<Hyperparameters> points() const;
};

/// "throwing" (thesis 6.1), "thinning" (thesis 6.2), both with learning rates 0.001 and 0.0005
/// (Table 9), and "quick" (tiny, for tests). Throws std::invalid_argument for another name.
[[nodiscard]] GridSpec grid_preset(std::string_view name);
[[nodiscard]] std::vector<std::string> grid_preset_names();

struct GridProgress {
  std::size_t completed = 0;  ///< configurations finished so far, this one included
  std::size_t total = 0;
  std::size_t index = 0;  ///< this configuration's index in GridSpec::points()
  Hyperparameters hyperparameters;
  float validation_mae = 0.0F;
  int epochs_run = 0;
  int best_epoch = 0;
  double seconds = 0.0;
};
/// Called once per finished configuration, from worker threads but never concurrently.
using GridProgressCallback = std::function<void(const GridProgress&)>;

struct GridResult {
  Hyperparameters hyperparameters;
  std::uint64_t init_seed = 0;
  TrainingHistory history;
};

struct GridSearchOutcome {
  std::vector<GridResult> results;  ///< in GridSpec::points() order
  std::size_t best_index = 0;       ///< lowest validation MAE; ties go to the lower index
  MlpTrainingResult best;           ///< the winning model (trained on the same split)
};

/// Trains every configuration of `grid` on `train` and keeps the best by validation MAE.
/// `threads` = 0 uses std::thread::hardware_concurrency().
[[nodiscard]] GridSearchOutcome grid_search(const Dataset& train, const GridSpec& grid,
                                            const TrainingOptions& options, std::uint64_t seed,
                                            unsigned threads = 0,
                                            const GridProgressCallback& on_progress = {});

}  // namespace datethin::learning
