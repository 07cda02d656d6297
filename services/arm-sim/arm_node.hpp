#pragma once
// arm-sim's node: one instance is one arm. Trajectory, TaskCancel, SafetyStop and BunchTruth in;
// ArmState every control period, TaskOutcome at the end of every task, SimClock when it owns the
// clock. The motion is robot::ArmFollower's; the bookkeeping is arm_logic.hpp's.

#include "arm_logic.hpp"

#include "datethin/dds/node.hpp"
#include "datethin/motion/safety.hpp"
#include "datethin/robot/arm_follower.hpp"
#include "datethin/robot/throw_sim.hpp"
#include "datethin/runtime/config.hpp"

#include <deque>
#include <map>
#include <optional>
#include <random>
#include <string>

namespace datethin::armsim {

runtime::ConfigSchema config_schema();

struct ArmOptions {
  std::string arm_id;                 // empty: the instance name
  std::optional<double> rate_factor;  // set: arm-sim owns the clock and publishes SimClock
};

class ArmNode {
 public:
  ArmNode(dds::ServiceNode& node, const runtime::Config& config, const ArmOptions& options);

 private:
  void on_trajectory(const datethin_Trajectory& t);
  // Why a trajectory planned before this arm started must not run (empty: it was not): after a
  // restart the arm is at home, not where the old plan left it (docs/services.md, Faults).
  [[nodiscard]] std::string planned_before_restart(const datethin_Trajectory& t,
                                                   const motion::Trajectory& m) const;
  void on_cancel(const datethin_TaskCancel& c);
  void on_safety(const datethin_SafetyStop& s);
  void on_truth(const datethin_BunchTruth& truth);
  void tick();
  void control_step(std::int64_t now_ns);
  void apply_safety();
  void publish_arm_state(const robot::ArmStatus& status);
  // Outcome of a task the follower ended (done, failed, cancelled).
  void publish_result(const robot::TaskResult& result,
                      std::optional<datethin_TaskStatus> status_override = {});
  // Outcome of a task that ends without running (cancelled in the queue, refused on arrival).
  void publish_unrun(const TaskInfo& info, datethin_TaskStatus status, const std::string& reason);
  void send_outcome(datethin_TaskOutcome& o, const TaskInfo& info);

  dds::ServiceNode& node_;
  std::string arm_id_;
  std::int64_t started_wall_ns_;
  // Plans from before a restart, held until kRestartQuarantineNs (monotonic) passes: one the
  // planner disposes meanwhile ended before the restart (its outcome was seen) and is dropped;
  // the rest end FAILED with the reason.
  struct Quarantined {
    TaskInfo info;
    std::int64_t fail_at_monotonic_ns;
    std::string reason;
  };
  std::map<std::uint64_t, Quarantined> quarantined_;
  void end_quarantined();
  double control_period_s_;
  double source_silence_s_;
  robot::ArmFollower follower_;
  TaskBook book_;
  SafetyLatch latch_;
  bool estopped_ = false;
  bool silent_ = false;
  StepSchedule schedule_;
  std::optional<OwnedTimeline> owned_;
  std::int64_t last_sim_clock_wall_ns_ = 0;
  std::int64_t sim_clock_period_ns_;
  double max_trajectory_s_;
  std::size_t max_queued_tasks_;
  std::size_t max_truth_fruitlets_;
  motion::Workspace
      reach_;  // what any HP6 reaches: Trajectory goals and waypoints beyond are refused
  std::map<std::uint64_t, TruthSummary> truths_;  // by bunch_id, bounded (oldest dropped)
  std::deque<std::uint64_t> truth_order_;
  std::mt19937_64 ik_rng_{20260101};
  // Per-step state of the running task (throwing release at peak tool speed).
  Eigen::Vector3d last_tool_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tool_velocity_mps_ = Eigen::Vector3d::Zero();
  std::uint64_t tracked_task_ = 0;
  double tracked_time_s_ = 0.0;
  robot::ReleaseTracker release_;

  // Declared after node_: destroyed before it.
  dds::Reader<datethin_Trajectory> trajectory_reader_;
  dds::Reader<datethin_TaskCancel> cancel_reader_;
  dds::Reader<datethin_SafetyStop> safety_reader_;
  dds::Reader<datethin_BunchTruth> truth_reader_;
  dds::Writer<datethin_ArmState> state_writer_;
  dds::Writer<datethin_TaskOutcome> outcome_writer_;
  std::optional<dds::Writer<datethin_SimClock>> clock_writer_;
};

}  // namespace datethin::armsim
