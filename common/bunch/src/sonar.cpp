#include "datethin/bunch/sonar.hpp"

#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"

namespace datethin::bunch {

SonarConfig default_sonar_config() {
  SonarConfig config;
  config.base_T_sonar = default_camera_pose();
  return config;
}

SonarReading read_sonar(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                        const SonarConfig& config, Engine& engine) {
  SonarReading reading;
  reading.true_range_m =
      (bundling_point_base_m(bunch, base_T_bunch) - config.base_T_sonar.translation()).norm();
  reading.true_fruitlet_load = fruitlet_load(bunch);
  const double range_noise = uniform(engine, -config.range_error_m, config.range_error_m);
  const double load_factor =
      1.0 + uniform(engine, -config.load_relative_error, config.load_relative_error);
  reading.range_m = reading.true_range_m + range_noise;
  reading.fruitlet_load_estimate = reading.true_fruitlet_load * load_factor;
  return reading;
}

}  // namespace datethin::bunch
