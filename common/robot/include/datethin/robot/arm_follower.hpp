#pragma once
// One arm following Cartesian trajectories at a fixed control rate: IK per period, then joint speed
// and position limits. Pure (no DDS, no clock): the caller passes the runtime clock's time to
// step().

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "datethin/motion/trajectory.hpp"
#include "datethin/robot/hp6.hpp"

namespace datethin::robot {

enum class ArmMode { idle, running, holding, emergency_stopped };
enum class TaskStatus { done, failed, cancelled };

const char* to_string(ArmMode mode) noexcept;
const char* to_string(TaskStatus status) noexcept;

struct FollowerConfig {
  double control_period_s = 0.004;  ///< 250 Hz
  double goal_tolerance_m =
      0.002;  ///< done when the tool is this close to the goal after the trajectory ends
  double settle_timeout_s = 1.0;  ///< after the trajectory's end, time allowed to reach the goal
  double source_timeout_s =
      0.0;  ///< > 0: hold by itself when note_source_alive() is older than this
  bool track_orientation = false;  ///< IK on position + waypoint tool orientation
  /// Tracking IK: seeded with the current joints only (no branch jumps), few iterations.
  IkOptions ik{1e-6, 1e-5, 50, 0.01, 0.2, 0, false};
};

struct ArmTask {
  ArmTask() = default;
  ArmTask(std::uint64_t id, std::uint32_t rev, motion::Trajectory traj,
          std::optional<double> cut_s = std::nullopt)
      : task_id(id), revision(rev), trajectory(std::move(traj)), cut_time_s(cut_s) {}

  std::uint64_t task_id = 0;
  std::uint32_t revision = 0;
  motion::Trajectory trajectory;
  /// Thinning: the moment of the cut on the trajectory's clock (motion::cut_index's waypoint). The
  /// tool position then is the task's cut position and the waypoint there its goal. Empty: the end.
  std::optional<double> cut_time_s;
};

struct TaskResult {
  std::uint64_t task_id = 0;
  std::uint32_t revision = 0;
  TaskStatus status = TaskStatus::done;
  std::string reason;  ///< empty when done
  Eigen::Vector3d final_tool_position_m = Eigen::Vector3d::Zero();
  /// Where the tool was at the cut time (the first control period at or after it); the final tool
  /// position when the task has no cut time or ended before it (cut_reached false).
  Eigen::Vector3d cut_tool_position_m = Eigen::Vector3d::Zero();
  bool cut_reached = false;
  /// The last waypoint, or with a cut time the waypoint at the cut time.
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  double movement_error_m = 0.0;  ///< |cut tool position - goal| (no cut time: the final position)
  double max_tracking_error_m = 0.0;
  double elapsed_s = 0.0;  ///< task clock (holds excluded)
};

struct ArmStatus {
  JointVector joint_position_rad = JointVector::Zero();
  JointVector joint_velocity_radps = JointVector::Zero();
  Eigen::Isometry3d tool_pose = Eigen::Isometry3d::Identity();
  ArmMode mode = ArmMode::idle;
  bool hold_requested = false;
  bool source_silent = false;
  std::optional<std::uint64_t> active_task_id;
  std::size_t queue_length = 0;
  double tracking_error_m = 0.0;  ///< |tool - commanded waypoint| this period
};

class ArmFollower {
 public:
  ArmFollower(Hp6Kinematics kinematics, FollowerConfig config,
              const JointVector& initial_joint_position_rad);

  /// Queues a task (FIFO), or replaces the trajectory of an active/queued task with a newer
  /// revision (the active task's clock restarts: a re-planned trajectory begins at the arm's
  /// current state). Returns false for a stale or duplicate revision, or a trajectory that is
  /// empty. No-op while e-stopped.
  bool submit(ArmTask task);
  /// Removes a queued task or aborts the active one; returns the result for the active one.
  std::optional<TaskResult> cancel(std::uint64_t task_id, const std::string& reason);

  void hold() noexcept { hold_requested_ = true; }
  void resume() noexcept { hold_requested_ = false; }
  /// Latches: stops immediately, fails the active task, drops the queue. Cleared by
  /// reset_emergency_stop().
  std::optional<TaskResult> emergency_stop(const std::string& reason);
  void reset_emergency_stop() noexcept;
  /// The trajectory source was heard from at now_s (for the silent-source hold).
  void note_source_alive(double now_s) noexcept { last_source_s_ = now_s; }

  /// One control period at runtime time now_s. Returns a result when a task ends this period.
  std::optional<TaskResult> step(double now_s);

  ArmStatus status() const;
  const Hp6Kinematics& kinematics() const noexcept { return kinematics_; }
  const FollowerConfig& config() const noexcept { return config_; }

 private:
  TaskResult finish(TaskStatus status, std::string reason);

  Hp6Kinematics kinematics_;
  FollowerConfig config_;
  JointVector q_;
  JointVector qd_ = JointVector::Zero();
  std::optional<ArmTask> active_;
  std::deque<ArmTask> queue_;
  double task_time_s_ = 0.0;
  struct Cut {
    Eigen::Vector3d tool_m;  ///< the tool at the cut time
    Eigen::Vector3d goal_m;  ///< the waypoint at the cut time
  };
  std::optional<Cut> cut_;  ///< the active task's cut, once its cut time has come
  double max_tracking_error_m_ = 0.0;
  double tracking_error_m_ = 0.0;
  bool hold_requested_ = false;
  bool estopped_ = false;
  bool source_silent_ = false;
  std::optional<double> last_source_s_;
};

}  // namespace datethin::robot
