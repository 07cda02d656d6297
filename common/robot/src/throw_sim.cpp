#include "datethin/robot/throw_sim.hpp"

#include "datethin/motion/offline_plan.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>

namespace datethin::robot {

void ReleaseTracker::observe(const Eigen::Vector3d& tool_m,
                             const Eigen::Vector3d& tool_velocity_mps,
                             double task_time_s) noexcept {
  const double speed = tool_velocity_mps.norm();
  if (speed > peak_speed_mps_) {
    peak_speed_mps_ = speed;
    release_ = ReleaseState{tool_m, tool_velocity_mps};
    release_time_s_ = task_time_s;
  }
}

Eigen::Vector3d throw_end_point(double angle_deg, double height_m, double radius_m) {
  const double a = angle_deg * std::numbers::pi / 180.0;
  return {radius_m * std::cos(a), radius_m * std::sin(a), height_m};
}

motion::Workspace throwing_workspace() {
  motion::Workspace w;
  w.min_height_m = 0.02;
  return w;
}

ThrowSimulator::ThrowSimulator(motion::TdmpPlanner planner, ThrowSimulationConfig config,
                               Hp6Kinematics kinematics)
    : planner_(std::move(planner)), config_(std::move(config)), kinematics_(std::move(kinematics)) {
  if (planner_.typical().size() < 2)
    throw std::invalid_argument("ThrowSimulator: empty typical trajectory");
  // Fixed seed: the random IK restarts (used only if the home seed fails) are part of the setup.
  std::mt19937_64 rng(7);
  const runtime::Result<IkSolution> ik =
      kinematics_.solve_position(typical_start(), kinematics_.home(), IkOptions{}, &rng);
  if (!ik) {
    throw std::invalid_argument("ThrowSimulator: typical start unreachable: " +
                                ik.refusal().reason());
  }
  start_joints_ = ik->joint_position_rad;
}

Eigen::Vector3d ThrowSimulator::typical_start() const {
  return planner_.typical().start();
}

ThrowOutcome ThrowSimulator::simulate(const ThrowMetaParameters& meta, FlightModel model) const {
  return simulate_from(meta, model, start_joints_);
}

namespace {

// Why the meta parameters cannot be thrown, or empty.
std::string meta_problem(const ThrowMetaParameters& meta) {
  if (!std::isfinite(meta.angle_deg) || !std::isfinite(meta.height_m) ||
      !std::isfinite(meta.radius_m) || !std::isfinite(meta.tau_s)) {
    return "meta parameters not finite";
  }
  if (!(meta.radius_m > 0.0)) return "throw radius must be > 0";
  return {};
}

// arm-sim: one follower step per control period; the tool velocity is the finite difference over
// one period; the task's first period is not a release candidate (arm-sim starts tracking the
// task there). Fills out.arm and out.final_joints_rad; false with out.reason when the arm failed.
bool follow_throw(const Hp6Kinematics& kinematics, const FollowerConfig& follower,
                  const JointVector& initial_joints_rad, const motion::Trajectory& trajectory,
                  const Eigen::Vector3d& tool_start, std::vector<ThrowTracePoint>* trace,
                  ReleaseTracker& tracker, ThrowOutcome& out) {
  ArmFollower arm(kinematics, follower, initial_joints_rad);
  if (!arm.submit(ArmTask{1, 1, trajectory})) {
    out.reason = "arm: trajectory refused";
    return false;
  }
  const double period = follower.control_period_s;
  const auto max_steps =
      static_cast<long>(std::ceil((trajectory.duration_s() + follower.settle_timeout_s) / period)) +
      2;
  Eigen::Vector3d last_tool = tool_start;
  std::optional<TaskResult> result;
  for (long k = 1; k <= max_steps && !result; ++k) {
    result = arm.step(static_cast<double>(k) * period);
    const Eigen::Vector3d tool = arm.status().tool_pose.translation();
    const Eigen::Vector3d velocity = (tool - last_tool) / period;
    last_tool = tool;
    const double t = static_cast<double>(k) * period;
    if (k > 1) tracker.observe(tool, velocity, t);
    if (trace != nullptr)
      trace->push_back({t, tool, velocity, trajectory.sample(t).velocity_mps.norm()});
  }
  if (!result) {
    out.reason = "arm: the task did not end";
    return false;
  }
  out.arm = *result;
  out.final_joints_rad = arm.status().joint_position_rad;
  if (result->status != TaskStatus::done) {
    out.reason = "arm: " + result->reason;
    return false;
  }
  return true;
}

}  // namespace

ThrowOutcome ThrowSimulator::simulate_from(
    const ThrowMetaParameters& meta, FlightModel model, const JointVector& initial_joints_rad,
    std::vector<ThrowTracePoint>* trace, const std::optional<Eigen::Vector3d>& plan_start_m) const {
  ThrowOutcome out;
  out.reason = meta_problem(meta);
  if (!out.reason.empty()) return out;
  const std::string limits = kinematics_.config().joint_limits.first_violation(initial_joints_rad);
  if (!limits.empty()) {
    out.reason = "initial joints: " + limits;
    return out;
  }
  const Eigen::Vector3d tool_start = kinematics_.forward(initial_joints_rad).translation();
  out.start_m = plan_start_m.value_or(tool_start);
  if (!out.start_m.allFinite()) {
    out.reason = "plan start not finite";
    return out;
  }
  out.end_point_m = throw_end_point(meta.angle_deg, meta.height_m, meta.radius_m);

  // tdmp-planner: plan from the arm's tool position, identity tool orientation, tau + settle.
  motion::PlanRequest request;
  request.start_m = out.start_m;
  request.goal_m = out.end_point_m;
  request.tau_s = meta.tau_s;
  request.dt_s = config_.dt_s;
  request.settle_s = config_.settle_s;
  const runtime::Result<motion::Plan> plan =
      motion::plan_and_check(planner_, request, config_.workspace, std::nullopt);
  if (!plan) {
    out.reason = "planner: " + plan.refusal().reason();
    return out;
  }

  ReleaseTracker tracker;
  if (!follow_throw(kinematics_, config_.follower, initial_joints_rad, plan->trajectory, tool_start,
                    trace, tracker, out))
    return out;
  if (!tracker.released()) {
    out.reason = "arm: no release (the task ended in its first period)";
    return out;
  }
  out.release = tracker.release();
  out.release_time_s = tracker.release_time_s();
  out.peak_speed_mps = tracker.peak_speed_mps();
  const std::optional<Landing> landing =
      land(model, out.release, meta.angle_deg, meta.radius_m, config_.flight);
  if (!landing) {
    out.reason = std::string("flight (") + to_string(model) + "): no landing on the floor";
    return out;
  }
  out.landing = *landing;
  out.ok = true;
  return out;
}

}  // namespace datethin::robot
