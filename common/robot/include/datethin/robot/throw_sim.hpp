#pragma once
// A throw without DDS, through the code the services run (issue 7 item 1, docs/throwing.md):
// meta parameters (beta, h, R, tau) -> the end point (R cos beta, R sin beta, h) -> Tight DMP of
// the typical throw (motion::plan_and_check with tdmp-planner's defaults) -> robot::ArmFollower at
// arm-sim's control rate and limits -> release at the peak tool speed (ReleaseTracker, which
// arm-sim uses too)
// -> flight model -> landing (r, alpha).

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "datethin/motion/safety.hpp"
#include "datethin/motion/tdmp.hpp"
#include "datethin/robot/arm_follower.hpp"
#include "datethin/robot/flight.hpp"
#include "datethin/robot/hp6.hpp"

namespace datethin::robot {

/// Release at the moment of peak tool speed. Feed it the tool position and the finite-difference
/// tool velocity of every control period of one task (arm-sim: every period after the task's
/// first); the fastest observation is the release.
class ReleaseTracker {
 public:
  void reset() noexcept { peak_speed_mps_ = -1.0; }
  void observe(const Eigen::Vector3d& tool_m, const Eigen::Vector3d& tool_velocity_mps,
               double task_time_s) noexcept;
  [[nodiscard]] bool released() const noexcept { return peak_speed_mps_ >= 0.0; }
  [[nodiscard]] const ReleaseState& release() const noexcept { return release_; }
  [[nodiscard]] double release_time_s() const noexcept { return release_time_s_; }
  [[nodiscard]] double peak_speed_mps() const noexcept { return peak_speed_mps_; }

 private:
  double peak_speed_mps_ = -1.0;
  ReleaseState release_{};
  double release_time_s_ = 0.0;
};

struct ThrowMetaParameters {
  double angle_deg = 0.0;  ///< beta
  double height_m = 0.0;   ///< h
  double radius_m = 0.0;   ///< R
  double tau_s = 5.0;      ///< thesis 5.2.1
};

/// The throw's end point in the base frame: (R cos beta, R sin beta, h) (as tdmp-planner).
Eigen::Vector3d throw_end_point(double angle_deg, double height_m, double radius_m);

/// The workspace the throwing experiment runs tdmp-planner with: its defaults except the lowest
/// tool height, 0.02 m instead of 0.05 m, since the thesis's end heights h start at 40 mm above the
/// floor.
motion::Workspace throwing_workspace();

/// The defaults are the services' defaults: tdmp-planner (dt_s 0.01, settle_s 0.3, workspace as
/// throwing_workspace()) and arm-sim (control_rate_hz 100, goal_tolerance_m 0.002, settle_timeout_s
/// 1).
struct ThrowSimulationConfig {
  double dt_s = 0.01;
  double settle_s = 0.3;
  std::optional<motion::Workspace> workspace = throwing_workspace();
  FollowerConfig follower = [] {
    FollowerConfig f;
    f.control_period_s = 0.01;
    f.goal_tolerance_m = 0.002;
    f.settle_timeout_s = 1.0;
    return f;
  }();
  FlightParameters flight{};
};

struct ThrowOutcome {
  bool ok = false;
  std::string reason;  ///< empty when ok
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_point_m = Eigen::Vector3d::Zero();
  ReleaseState release{};
  double release_time_s = 0.0;  ///< task clock
  double peak_speed_mps = 0.0;
  Landing landing{};
  TaskResult arm{};  ///< the follower's result (movement error, tracking error, ...)
  JointVector final_joints_rad = JointVector::Zero();
};

/// One control period of the executed throw (for plots of the velocity profile).
struct ThrowTracePoint {
  double time_s = 0.0;  ///< task clock
  Eigen::Vector3d tool_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d tool_velocity_mps =
      Eigen::Vector3d::Zero();     ///< finite difference over the period
  double planned_speed_mps = 0.0;  ///< |velocity| of the planned waypoint then
};

class ThrowSimulator {
 public:
  /// `planner` holds the typical throwing trajectory (common/motion/data/throw.csv for the
  /// services).
  explicit ThrowSimulator(motion::TdmpPlanner planner, ThrowSimulationConfig config = {},
                          Hp6Kinematics kinematics = Hp6Kinematics());

  /// The thesis's start (5.2.1: the tool low and close to the base): the typical trajectory's first
  /// point.
  [[nodiscard]] Eigen::Vector3d typical_start() const;
  /// Joints that put the tool on typical_start() (IK from the home seed; deterministic).
  [[nodiscard]] const JointVector& typical_start_joints() const noexcept { return start_joints_; }

  /// The throw from typical_start_joints().
  [[nodiscard]] ThrowOutcome simulate(const ThrowMetaParameters& meta, FlightModel model) const;
  /// The throw from the arm at `initial_joints_rad` (the plan starts at its tool position, as
  /// tdmp-planner plans from ArmState). Never throws for bad input: ok = false with the reason.
  /// `trace`, when given, receives every control period. `plan_start_m`, when given, is where the
  /// plan starts instead of the arm's tool position (tdmp-planner starts a queued task at the
  /// previous task's goal, which the arm reached only within its goal tolerance).
  [[nodiscard]] ThrowOutcome simulate_from(
      const ThrowMetaParameters& meta, FlightModel model, const JointVector& initial_joints_rad,
      std::vector<ThrowTracePoint>* trace = nullptr,
      const std::optional<Eigen::Vector3d>& plan_start_m = std::nullopt) const;

  [[nodiscard]] const ThrowSimulationConfig& config() const noexcept { return config_; }
  [[nodiscard]] const Hp6Kinematics& kinematics() const noexcept { return kinematics_; }

 private:
  motion::TdmpPlanner planner_;
  ThrowSimulationConfig config_;
  Hp6Kinematics kinematics_;
  JointVector start_joints_ = JointVector::Zero();
};

}  // namespace datethin::robot
