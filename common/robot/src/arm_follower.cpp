#include "datethin/robot/arm_follower.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace datethin::robot {

const char* to_string(ArmMode mode) noexcept {
  switch (mode) {
    case ArmMode::idle:
      return "idle";
    case ArmMode::running:
      return "running";
    case ArmMode::holding:
      return "holding";
    case ArmMode::emergency_stopped:
      return "emergency_stopped";
  }
  return "unknown";
}

const char* to_string(TaskStatus status) noexcept {
  switch (status) {
    case TaskStatus::done:
      return "done";
    case TaskStatus::failed:
      return "failed";
    case TaskStatus::cancelled:
      return "cancelled";
  }
  return "unknown";
}

ArmFollower::ArmFollower(Hp6Kinematics kinematics, FollowerConfig config,
                         const JointVector& initial_q)
    : kinematics_(std::move(kinematics)), config_(config), q_(initial_q) {
  if (!(config_.control_period_s > 0.0))
    throw std::invalid_argument("ArmFollower: control period must be > 0");
  const std::string why = kinematics_.config().joint_limits.first_violation(initial_q);
  if (!why.empty()) throw std::invalid_argument("ArmFollower: initial joint position: " + why);
}

bool ArmFollower::submit(ArmTask task) {
  if (estopped_ || task.trajectory.empty()) return false;
  if (active_ && active_->task_id == task.task_id) {
    if (task.revision <= active_->revision) return false;
    active_ = std::move(task);
    task_time_s_ = 0.0;
    return true;
  }
  for (ArmTask& queued : queue_) {
    if (queued.task_id == task.task_id) {
      if (task.revision <= queued.revision) return false;
      queued = std::move(task);  // keeps its place in the queue
      return true;
    }
  }
  queue_.push_back(std::move(task));
  return true;
}

TaskResult ArmFollower::finish(TaskStatus status, std::string reason) {
  TaskResult r;
  r.task_id = active_->task_id;
  r.revision = active_->revision;
  r.status = status;
  r.reason = std::move(reason);
  r.final_tool_position_m = kinematics_.forward(q_).translation();
  const motion::Trajectory& traj = active_->trajectory;
  r.cut_reached = cut_.has_value();
  if (cut_) {
    r.cut_tool_position_m = cut_->tool_m;
    r.goal_m = cut_->goal_m;
  } else {
    r.cut_tool_position_m = r.final_tool_position_m;
    r.goal_m = active_->cut_time_s ? traj.sample(*active_->cut_time_s).position_m
                                   : traj.waypoints.back().position_m;
  }
  r.movement_error_m = (r.cut_tool_position_m - r.goal_m).norm();
  cut_.reset();
  r.max_tracking_error_m = max_tracking_error_m_;
  r.elapsed_s = task_time_s_;
  active_.reset();
  task_time_s_ = 0.0;
  max_tracking_error_m_ = 0.0;
  tracking_error_m_ = 0.0;
  return r;
}

std::optional<TaskResult> ArmFollower::cancel(std::uint64_t task_id, const std::string& reason) {
  if (active_ && active_->task_id == task_id) {
    qd_.setZero();
    return finish(TaskStatus::cancelled, reason);
  }
  queue_.erase(std::remove_if(queue_.begin(), queue_.end(),
                              [&](const ArmTask& t) { return t.task_id == task_id; }),
               queue_.end());
  return std::nullopt;
}

std::optional<TaskResult> ArmFollower::emergency_stop(const std::string& reason) {
  estopped_ = true;
  qd_.setZero();
  queue_.clear();
  if (active_) return finish(TaskStatus::failed, "emergency stop: " + reason);
  return std::nullopt;
}

void ArmFollower::reset_emergency_stop() noexcept {
  estopped_ = false;
}

std::optional<TaskResult> ArmFollower::step(double now_s) {
  const double dt = config_.control_period_s;
  source_silent_ = config_.source_timeout_s > 0.0 && last_source_s_.has_value() &&
                   now_s - *last_source_s_ > config_.source_timeout_s;
  if (estopped_ || hold_requested_ || source_silent_) {
    qd_.setZero();  // hold: the joints stay where they are, the task clock stops
    return std::nullopt;
  }
  if (!active_) {
    if (queue_.empty()) {
      qd_.setZero();
      return std::nullopt;
    }
    active_ = std::move(queue_.front());
    queue_.pop_front();
    task_time_s_ = 0.0;
    cut_.reset();
    max_tracking_error_m_ = 0.0;
  }
  task_time_s_ += dt;
  const motion::Trajectory& traj = active_->trajectory;
  const motion::Waypoint target = traj.sample(task_time_s_);
  const runtime::Result<IkSolution> ik = [&] {
    if (!config_.track_orientation)
      return kinematics_.solve_position(target.position_m, q_, config_.ik);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = target.tool_orientation.normalized().toRotationMatrix();
    pose.translation() = target.position_m;
    return kinematics_.solve_pose(pose, q_, config_.ik);
  }();
  if (!ik) {
    qd_.setZero();
    char buf[160];
    std::snprintf(buf, sizeof buf, "waypoint at t = %.3f s unreachable: ", task_time_s_);
    return finish(TaskStatus::failed, buf + ik.refusal().reason());
  }
  // Speed limits: move at most speed_limit * dt per joint towards the IK solution, then the box.
  const JointVector& vmax = kinematics_.config().speed_limit_radps;
  const JointVector dq = (ik->joint_position_rad - q_).cwiseMax(-vmax * dt).cwiseMin(vmax * dt);
  const JointVector q_next = kinematics_.config().joint_limits.clamp(q_ + dq);
  qd_ = (q_next - q_) / dt;
  q_ = q_next;
  const Eigen::Vector3d tool = kinematics_.forward(q_).translation();
  tracking_error_m_ = (tool - target.position_m).norm();
  max_tracking_error_m_ = std::max(max_tracking_error_m_, tracking_error_m_);
  // The cut happens once per task: a newer revision after it (its clock restarted) does not cut
  // again.
  if (active_->cut_time_s && !cut_ && task_time_s_ >= *active_->cut_time_s - 1e-9) {
    cut_ = Cut{tool, traj.sample(*active_->cut_time_s).position_m};
  }
  const double end_s = traj.duration_s();
  if (task_time_s_ >= end_s) {
    const double goal_error = (tool - traj.waypoints.back().position_m).norm();
    if (goal_error <= config_.goal_tolerance_m) {
      qd_.setZero();
      return finish(TaskStatus::done, {});
    }
    if (task_time_s_ >= end_s + config_.settle_timeout_s) {
      qd_.setZero();
      char buf[120];
      std::snprintf(buf, sizeof buf, "goal not reached within the settle time (%.4f m off)",
                    goal_error);
      return finish(TaskStatus::failed, buf);
    }
  }
  return std::nullopt;
}

ArmStatus ArmFollower::status() const {
  ArmStatus s;
  s.joint_position_rad = q_;
  s.joint_velocity_radps = qd_;
  s.tool_pose = kinematics_.forward(q_);
  s.hold_requested = hold_requested_;
  s.source_silent = source_silent_;
  if (estopped_)
    s.mode = ArmMode::emergency_stopped;
  else if (hold_requested_ || source_silent_)
    s.mode = ArmMode::holding;
  else if (active_)
    s.mode = ArmMode::running;
  else
    s.mode = ArmMode::idle;
  if (active_) s.active_task_id = active_->task_id;
  s.queue_length = queue_.size();
  s.tracking_error_m = tracking_error_m_;
  return s;
}

}  // namespace datethin::robot
