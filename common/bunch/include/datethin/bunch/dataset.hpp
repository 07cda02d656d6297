#pragma once
// Offline dataset writer: DIR/bunches.csv and optionally one PNG per bunch, using all cores.
// Output is a function of (whorl, epoch, count, seed, first id, image mode, camera) only: each
// bunch has its own seed derived from the dataset seed and its index, and rows are written in id
// order, so the thread count changes nothing.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"

namespace datethin::bunch {

enum class ImageMode { none, clean, cluttered };

struct DatasetConfig {
  Whorl whorl{Whorl::first};
  Epoch epoch{Epoch::first};
  int count{100};
  std::uint64_t seed{1};
  std::uint64_t first_bunch_id{1};
  std::filesystem::path out_dir;
  ImageMode images{ImageMode::none};
  int threads{0};  ///< 0: std::thread::hardware_concurrency()
  PinholeCamera camera{};
  GeometryRules rules{};  ///< the bunch model's choices (FirstFruitletReading among them)
};

/// Seed of the bunch at `index` in a dataset seeded with `dataset_seed`.
[[nodiscard]] std::uint64_t bunch_seed(std::uint64_t dataset_seed, std::uint64_t index);

/// Everything a dataset row holds about one bunch.
struct BunchRecord {
  std::uint64_t bunch_id{};
  std::uint64_t seed{};
  Whorl whorl{Whorl::first};
  Epoch epoch{Epoch::first};
  BunchParameters parameters;
  int fruitlet_load{};
  AxialTruth axial;  ///< L, FD and the fruits a perfect cut keeps, along the reference axis
  Eigen::Vector3d bundling_point_base_m{Eigen::Vector3d::Zero()};
};

/// The record of a bunch at `base_T_bunch` seen by `camera` (the view sets the axis of L and FD).
[[nodiscard]] BunchRecord make_record(std::uint64_t bunch_id, const Bunch& bunch,
                                      const Eigen::Isometry3d& base_T_bunch,
                                      const PinholeCamera& camera);
/// The CSV header line (no newline) and one row (no newline). Doubles are printed with 17
/// significant digits so a row reads back to the same value.
[[nodiscard]] std::string csv_header();
[[nodiscard]] std::string csv_row(const BunchRecord& record);

/// Called after each bunch with (done, total); calls are serialised but come from worker threads.
using DatasetProgress = std::function<void(int done, int total)>;

struct DatasetSummary {
  int bunches{};
  int images{};
  std::filesystem::path csv_path;
};

/// Writes the dataset; throws std::runtime_error when the directory or a file cannot be written.
DatasetSummary write_dataset(const DatasetConfig& config, const DatasetProgress& progress = {});

}  // namespace datethin::bunch
