#include "datethin/learning/grid_search.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <thread>

namespace datethin::learning {

std::vector<Hyperparameters> GridSpec::points() const {
  std::vector<Hyperparameters> out;
  for (const int l : hidden_layers)
    for (const int n : neurons)
      for (const float lr : learning_rates) out.push_back({l, n, lr});
  return out;
}

GridSpec grid_preset(std::string_view name) {
  if (name == "throwing") return {"throwing", {3, 5, 7, 8}, {10, 20, 32, 64}, {1e-3F, 5e-4F}};
  if (name == "thinning") return {"thinning", {9, 17, 21, 33}, {16, 32, 64, 128}, {1e-3F, 5e-4F}};
  // The corner of the thinning grid around the thesis' winner (21 x 128), a quarter of its cost:
  // for the eight whorl/epoch combinations beyond the thesis' 1st/1st
  // (bench/learning/thinning_experiment.sh).
  if (name == "thinning-small") return {"thinning-small", {9, 21}, {64, 128}, {1e-3F, 5e-4F}};
  if (name == "quick") return {"quick", {1, 2}, {8, 16}, {1e-2F}};
  throw std::invalid_argument("unknown grid preset '" + std::string(name) +
                              "' (known: throwing, thinning, thinning-small, quick)");
}

std::vector<std::string> grid_preset_names() {
  return {"throwing", "thinning", "thinning-small", "quick"};
}

GridSearchOutcome grid_search(const Dataset& train, const GridSpec& grid,
                              const TrainingOptions& options, std::uint64_t seed, unsigned threads,
                              const GridProgressCallback& on_progress) {
  const std::vector<Hyperparameters> points = grid.points();
  if (points.empty()) throw std::invalid_argument("grid_search: grid '" + grid.name + "' is empty");
  if (threads == 0) threads = std::max(1U, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, static_cast<unsigned>(points.size()));

  const ValidationSplit split =
      split_for_validation(train.size(), options.validation_fraction, derive_seed(seed, 0xC0FFEEU));

  // Biggest networks first so the last configuration to finish is a small one (better load
  // balance).
  std::vector<std::size_t> schedule(points.size());
  std::iota(schedule.begin(), schedule.end(), std::size_t{0});
  const auto cost = [&](std::size_t i) {
    return static_cast<double>(points[i].hidden_layers) * points[i].neurons * points[i].neurons;
  };
  std::stable_sort(schedule.begin(), schedule.end(),
                   [&](std::size_t a, std::size_t b) { return cost(a) > cost(b); });

  GridSearchOutcome outcome;
  outcome.results.resize(points.size());
  std::optional<MlpTrainingResult> best;
  std::size_t best_index = 0;
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::size_t completed = 0;
  std::exception_ptr failure;

  const auto worker = [&] {
    for (;;) {
      const std::size_t slot = next.fetch_add(1);
      if (slot >= schedule.size()) return;
      const std::size_t i = schedule[slot];
      {
        const std::lock_guard lock(mutex);
        if (failure) return;
      }
      try {
        const std::uint64_t init_seed = derive_seed(seed, i);
        MlpTrainingResult trained = train_mlp(train, split, points[i], options, init_seed);
        const std::lock_guard lock(mutex);
        outcome.results[i] = {points[i], init_seed, trained.history};
        ++completed;
        const float mae = trained.history.best_validation_mae;
        // Order-independent choice: lower MAE wins, equal MAE goes to the lower index.
        if (!best || mae < best->history.best_validation_mae ||
            (mae == best->history.best_validation_mae && i < best_index)) {
          best = std::move(trained);
          best_index = i;
        }
        if (on_progress) {
          const auto& h = outcome.results[i].history;
          on_progress(
              {completed, points.size(), i, points[i], mae, h.epochs_run, h.best_epoch, h.seconds});
        }
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        return;
      }
    }
  };

  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  outcome.best_index = best_index;
  outcome.best = std::move(*best);
  return outcome;
}

}  // namespace datethin::learning
