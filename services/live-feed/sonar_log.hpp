#pragma once
// Sonar readings of a live feed from a CSV file (docs/vision.md, "Live feed"): a header row, then
// one reading per row. Columns by name, in any order, others ignored:
//   range_m          distance to the bunch (m), required
//   fruitlet_load    the sensor's fruitlet-load estimate, required
//   frame            the frame sequence (1 = the first frame the feed publishes) the reading goes
//                    with; without this column row i goes with frame i
//   fruitlet_load_error_fraction  half-width of the load error; default from config
// Blank lines and lines starting with '#' are skipped. Pure C++, no DDS.
#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace datethin::live {

class SonarLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SonarRow {
  double range_m{};
  double fruitlet_load{};
  double error_fraction{};
};

/// Readings by frame sequence. Throws SonarLogError naming file, line and column for a missing
/// column, a cell that is not a finite number, a negative or fractional frame, or a frame given
/// twice.
[[nodiscard]] std::map<std::uint64_t, SonarRow> read_sonar_log(const std::filesystem::path& path,
                                                               double default_error_fraction);

}  // namespace datethin::live
