#pragma once
// `bunch-generator dataset`: offline datasets, no DDS, progress bar on stderr.
//  - train/test (default): the thesis's tuples (5.2.2). Per bunch the frame is rendered, the sonar
//    read (FL with its +-10 % error, seeded from the bunch), and the task parameters LS, WS, AS
//    perceived by datethin::vision::perceive, the same code and inputs the sensor-fusion service
//    uses; L is the true remaining length. DIR/train.csv, DIR/test.csv (docs/bunch-generator.md).
//  - --count: only the ground truth, the library's write_dataset (DIR/bunches.csv).

#include "generator_config.hpp"

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/runtime/config.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>

namespace datethin::generator {

// Salts of a bunch's own streams, shared with the live generator (docs/bunch-model.md): row i of a
// dataset sees the same sonar noise and background as bunch i of `bunch-generator --seed S`.
inline constexpr std::uint64_t kSonarSalt = 0x50A4ULL;
inline constexpr std::uint64_t kClutterSalt = 0xBAC6A0D5ULL;

struct PerceptionDatasetConfig {
  bunch::Whorl whorl{bunch::Whorl::first};
  bunch::Epoch epoch{bunch::Epoch::first};
  int train_count{800};
  int test_count{
      200};  ///< the bunches after the train rows: indices train_count ... (disjoint seeds)
  std::uint64_t seed{1};
  std::uint64_t first_bunch_id{1};
  std::filesystem::path out_dir;
  bool clutter{false};
  bool images{false};  ///< bunch_000001.png: the rendered frame
  bool debug_images{
      false};      ///< debug_000001.png: vision::draw_result with the exact reference rectangle
  int threads{0};  ///< 0: all cores
  bunch::PinholeCamera camera{};
  bunch::GeometryRules rules{};
  double bunch_distance_m{1.6};
  double sonar_load_error_fraction{0.10};
  double sonar_range_error_m{0.01};
};

struct PerceptionDatasetSummary {
  int rows{};
  int flagged{};  ///< rows with quality_flags != 0
  int missing{};  ///< rows where perception found no bunch (LS = WS = AS = 0, flagged)
  int images{};
  std::filesystem::path train_csv;
  std::filesystem::path test_csv;
};

/// Header of train.csv / test.csv: the ground-truth columns of bunches.csv (bunch::csv_header),
/// then FL,LS,WS,AS,L,quality_flags and the perception details (no newline).
[[nodiscard]] std::string perception_csv_header();

/// Writes both files; the bytes depend on the config only (not on the thread count). Throws
/// std::runtime_error when a file cannot be written.
PerceptionDatasetSummary write_perception_dataset(
    const PerceptionDatasetConfig& config,
    const std::function<void(int done, int total)>& progress = {});

// Returns the exit code: 0 written, 1 the files could not be written, 2 bad arguments.
int run_dataset(const DatasetOptions& options, const runtime::Config& config, std::ostream& err);

}  // namespace datethin::generator
