#pragma once
// Synthetic sonar (DESIGN 4.2): range to the bunch and a fruitlet-load estimate with the thesis's
// uniform +-10 % error.
#include <Eigen/Geometry>

#include "datethin/bunch/bunch.hpp"

namespace datethin::bunch {

struct SonarConfig {
  /// Sensor pose in the base frame; by default beside the camera, same position and axes.
  Eigen::Isometry3d base_T_sonar{Eigen::Isometry3d::Identity()};
  double load_relative_error{0.10};  ///< uniform in [-e, +e] times the true load
  double range_error_m{0.01};        ///< uniform in [-e, +e] metres
};

/// Default: at the default camera position (1.2 m above the base origin).
[[nodiscard]] SonarConfig default_sonar_config();

struct SonarReading {
  double range_m{};                 ///< measured distance to the bundling point
  double fruitlet_load_estimate{};  ///< measured fruitlet load (not rounded: a sensor estimate)
  double true_range_m{};
  int true_fruitlet_load{};
};

/// One reading. Range is measured to the bundling point (the thesis converts image pixels to cm
/// with the range there). Consumes exactly two engine calls.
[[nodiscard]] SonarReading read_sonar(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                                      const SonarConfig& config, Engine& engine);

}  // namespace datethin::bunch
