#pragma once
// Geometric checks the planner applies before publishing a trajectory, and the re-plan throttle.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "datethin/motion/trajectory.hpp"

namespace datethin::motion {

/// Segment with a radius (rachis, a spikelet bundle) or a sphere (a = b).
struct Capsule {
  Eigen::Vector3d a_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  std::string name;
  double distance(const Eigen::Vector3d& p_m) const noexcept;  ///< signed: < 0 inside
};

struct KeepOutViolation {
  std::size_t waypoint_index = 0;
  double time_s = 0.0;
  std::string volume;
  double depth_m = 0.0;
  std::string reason() const;
};

/// Keep-out volume around rachis and bunch. The cut point necessarily lies at the bunch, so
/// waypoints within goal_clearance_m of the goal are exempt (the final cut stroke).
struct KeepOut {
  std::vector<Capsule> volumes;
  double goal_clearance_m = 0.05;
  std::optional<KeepOutViolation> first_violation(const Trajectory& trajectory) const;
};

/// Reachable workspace: a spherical shell around the shoulder (L axis) plus height bounds, base
/// frame.
struct Workspace {
  Eigen::Vector3d shoulder_m{0.0, 0.0, 0.45};  // on the S axis at the L-axis height (HP6 defaults)
  double min_radius_m = 0.25;
  double max_radius_m = 1.45;  // 0.15 + 0.57 + |(0.155, 0.635)| + 0.095 = 1.47 m, less a margin
  double min_height_m = 0.05;
  double max_height_m = 2.2;
  /// Empty string when inside; otherwise the reason (with the value and the bound).
  std::string check(const Eigen::Vector3d& p_m) const;
  /// First waypoint outside; empty when all are inside.
  std::string check_trajectory(const Trajectory& trajectory) const;
};

/// DESIGN 3: a new revision only when the goal moved more than min_goal_shift_m, and at most every
/// min_interval_s. Pure: the caller passes the runtime clock's time.
class ReplanThrottle {
 public:
  ReplanThrottle(double min_goal_shift_m, double min_interval_s) noexcept
      : min_goal_shift_m_(min_goal_shift_m), min_interval_s_(min_interval_s) {}

  /// Records the goal that the current plan was made for.
  void planned(double now_s, const Eigen::Vector3d& goal_m) noexcept;
  /// True if a re-plan towards goal_m is due now. Does not change state.
  bool should_replan(double now_s, const Eigen::Vector3d& goal_m) const noexcept;
  bool has_plan() const noexcept { return has_plan_; }

 private:
  double min_goal_shift_m_;
  double min_interval_s_;
  bool has_plan_ = false;
  double last_time_s_ = 0.0;
  Eigen::Vector3d last_goal_m_ = Eigen::Vector3d::Zero();
};

}  // namespace datethin::motion
