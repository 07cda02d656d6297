#pragma once
// Tight DMP (thesis 2.3.2.1): the typical trajectory is transformed to the requested start and goal
// with a similarity (see similarity.hpp), the DMP weights are fitted to the transformed path by
// least squares, and the DMP is rolled out with the requested tau and dt.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>

#include "datethin/motion/dmp.hpp"
#include "datethin/motion/trajectory.hpp"
#include "datethin/motion/typical_trajectory.hpp"
#include "datethin/runtime/refusal.hpp"

namespace datethin::motion {

struct PlanRequest {
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  double tau_s = 1.0;
  double dt_s = 0.01;
  /// Initial tool velocity; non-zero when re-planning from a moving arm.
  Eigen::Vector3d start_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond tool_orientation = Eigen::Quaterniond::Identity();
  /// Extra time after tau so the attractor settles on the goal (waypoints cover tau + settle).
  double settle_s = 0.0;
};

struct Plan {
  Trajectory trajectory;
  Dmp dmp;  ///< the fitted DMP (exportable parameters)
};

class TdmpPlanner {
 public:
  /// The typical trajectory is resampled to a uniform grid of fit_samples (0: keep its own count
  /// when uniform).
  explicit TdmpPlanner(TypicalTrajectory typical, DmpConfig config = {},
                       std::size_t fit_samples = 0);

  const TypicalTrajectory& typical() const noexcept { return typical_; }
  const DmpConfig& config() const noexcept { return config_; }

  /// The typical path carried onto request start/goal (same sample count and relative timing).
  std::vector<Eigen::Vector3d> transformed_path(const Eigen::Vector3d& start_m,
                                                const Eigen::Vector3d& goal_m) const;

  /// Validates inputs (finite, tau and dt > 0, dt <= tau), transforms, fits and rolls out; the
  /// refusal is Stage::motion's.
  runtime::Result<Plan> plan(const PlanRequest& request) const;

  /// Re-plan mid-motion: restarts the DMP at the arm's current position and velocity towards
  /// new_goal_m.
  runtime::Result<Plan> replan(
      const Eigen::Vector3d& current_position_m, const Eigen::Vector3d& current_velocity_mps,
      const Eigen::Vector3d& new_goal_m, double tau_s, double dt_s,
      const Eigen::Quaterniond& tool_orientation = Eigen::Quaterniond::Identity()) const;

 private:
  TypicalTrajectory typical_;
  DmpConfig config_;
  double demo_dt_s_ = 0.0;
};

}  // namespace datethin::motion
