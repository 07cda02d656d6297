#pragma once
// A typical (demonstrated) trajectory: CSV with header `t,x,y,z`, seconds and metres, base frame.

#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <vector>

namespace datethin::motion {

/// Thrown by the loaders; what() names the source (file) and the line and problem.
class TypicalTrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TypicalTrajectory {
  std::vector<double> time_s;  ///< strictly increasing, starts at 0 after loading
  std::vector<Eigen::Vector3d> position_m;

  std::size_t size() const noexcept { return time_s.size(); }
  double duration_s() const noexcept {
    return time_s.empty() ? 0.0 : time_s.back() - time_s.front();
  }
  const Eigen::Vector3d& start() const { return position_m.front(); }
  const Eigen::Vector3d& goal() const { return position_m.back(); }
  /// True when every step equals the mean step within 1e-9 relative.
  bool is_uniform() const noexcept;
  /// Linear resampling onto n uniform samples over the same duration.
  TypicalTrajectory resampled_uniform(std::size_t n) const;
};

TypicalTrajectory load_typical_trajectory(const std::string& path);
/// `source_name` is used in error messages (the file name when read from a file).
TypicalTrajectory parse_typical_trajectory(const std::string& csv_text,
                                           const std::string& source_name);

}  // namespace datethin::motion
