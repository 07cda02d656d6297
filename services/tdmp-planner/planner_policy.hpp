#pragma once
// tdmp-planner's policy without DDS: the first plan of a task, stale and newer revisions
// (runtime::TaskBook), the re-plan throttle (goal shift, interval, what is left of tau, a re-plan
// inside the stroke), the ArmState it follows, and the end of a task (outcome, cancel). Every call
// says what the node is to do (PlannerEvents); the runtime clock's time comes in as an argument, so
// tests need no clock and no topics.

#include "planner_logic.hpp"

#include "datethin.h"
#include "datethin/dds/input_refusal.hpp"
#include "datethin/motion/cut_approach.hpp"
#include "datethin/motion/safety.hpp"
#include "datethin/motion/tdmp.hpp"
#include "datethin/runtime/config.hpp"
#include "datethin/runtime/log.hpp"
#include "datethin/runtime/refusal.hpp"
#include "datethin/runtime/task_book.hpp"

#include <Eigen/Core>

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace datethin::planner {

runtime::ConfigSchema config_schema();

// The settings a config yields (also used by the offline `plan` subcommand for the checks).
struct PlannerSettings {
  std::string typical_thinning_path;
  std::string typical_throwing_path;
  double dt_s = 0.01;
  double settle_s = 0.3;
  double replan_min_goal_shift_m = 0.01;
  double replan_min_interval_s = 0.2;
  double replan_min_tau_s = 0.5;
  std::string arm_id;  // empty: follow any arm's ArmState, Trajectory.arm_id empty
  InputRules rules;
  KeepOutRule keep_out;
  motion::CutStroke cut;  // thinning: pre-cut offset, stroke, dwell, retreat (docs/tdmp-planner.md)
  motion::Workspace workspace;
  double dispose_grace_s = runtime::limits::kDefaultDisposeGraceS;
};
PlannerSettings settings_from(const runtime::Config& config);

// A Trajectory to publish. Its sequences are left empty: the node points them at `waypoints` and
// `dmp_weights` (axis-major) when it writes. Only once written does the node log `log_line` (info)
// and add `counters`; a failed write goes back to PlannerLogic::on_trajectory_not_written.
struct PlannedTrajectory {
  datethin_Trajectory sample{};
  std::vector<datethin_Waypoint> waypoints;
  std::vector<double> dmp_weights;
  std::vector<std::string> counters;
  std::string log_line;
};

// A task's Trajectory instance to dispose and unregister `grace` after now (arm-sim's restart
// quarantine waits for it).
struct Retirement {
  std::uint64_t task_id = 0;
  std::chrono::nanoseconds grace{0};
};

using runtime::LogLine;

// What one call asks the node to do, in this order: publish `trajectories`, refuse `rejections`,
// publish `outcomes`, retire `retirements`, add 1 to each of `counters`, log `logs`.
struct PlannerEvents {
  std::vector<PlannedTrajectory> trajectories{};
  std::vector<dds::InputRefusal> rejections{};  // "MetaParameters", "ArmState", "TaskCancel"
  std::vector<datethin_TaskOutcome> outcomes{};
  std::vector<Retirement> retirements{};
  std::vector<std::string> counters{};
  std::vector<LogLine> logs{};
};

class PlannerLogic {
 public:
  // Loads the typical trajectories of `settings`; throws runtime::ConfigError naming the key when
  // one cannot be read.
  explicit PlannerLogic(PlannerSettings settings);

  // `now_ns` is the runtime clock (simulated or wall): the throttle, the active task's elapsed
  // time and Trajectory.start_time_ns all use it.
  PlannerEvents on_meta(const datethin_MetaParameters& meta, std::int64_t now_ns);
  PlannerEvents on_arm_state(const datethin_ArmState& state, std::int64_t now_ns);
  PlannerEvents on_outcome(const datethin_TaskOutcome& outcome);
  PlannerEvents on_cancel(const datethin_TaskCancel& cancel);
  // Plans the deferred re-plans whose interval has passed.
  PlannerEvents tick(std::int64_t now_ns);
  // The node could not write `task_id`'s trajectory of the last call: what that plan changed is
  // undone, and the plan is refused as if it had failed ("trajectory write failed").
  PlannerEvents on_trajectory_not_written(std::uint64_t task_id);

  // Trajectories published and not yet ended (ServiceStatus tasks.open).
  [[nodiscard]] std::size_t tasks_open() const { return chain_.size(); }
  [[nodiscard]] std::size_t replans_pending() const { return pending_.size(); }
  [[nodiscard]] const PlannerSettings& settings() const { return settings_; }

 private:
  struct ArmSnapshot {
    Eigen::Vector3d tool_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
    std::uint64_t active_task_id = 0;
  };
  // Where and how a plan starts.
  struct PlanStart {
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
    double tau_s = 0.0;
    bool replanned = false;
    // A thinning re-plan inside the stroke: tau_s is the stroke left, there is no approach.
    bool stroke_only = false;
  };
  // What a published plan changed, kept until the node has written its Trajectory.
  struct Unwritten {
    datethin_MetaParameters meta{};
    Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
    std::optional<PlanChain::Entry> previous_entry;  // none: the task's first plan
    std::optional<motion::ReplanThrottle> previous_throttle;
    std::optional<std::int64_t> previous_segment_start_ns;
  };

  // Why an ArmState cannot be followed (dds::check_arm_state, joint limits, reach); nullopt if it
  // can.
  [[nodiscard]] std::optional<runtime::Refusal> check_arm_state(
      const datethin_ArmState& state) const;
  void plan_first(const datethin_MetaParameters& meta, const PlanInput& in, std::int64_t now_ns,
                  PlannerEvents& events);
  // A newer revision of a task that already has a trajectory: throttled re-plan.
  void revise(const datethin_MetaParameters& meta, const PlanInput& in,
              const PlanChain::Entry& entry, std::int64_t now_ns, PlannerEvents& events);
  // The active task's re-plan from the arm's tool position and velocity: whether it re-planned
  // (false: the cut is under way and nothing is re-planned), or the refusal.
  runtime::Result<bool> revise_active(const datethin_MetaParameters& meta, const PlanInput& in,
                                      const PlanChain::Entry& entry, std::int64_t now_ns,
                                      PlannerEvents& events);
  // Plans and adds the Trajectory to `events`, recording it in the chain and the throttle; the
  // refusal on failure.
  std::optional<runtime::Refusal> plan_and_publish(const datethin_MetaParameters& meta,
                                                   const PlanInput& in, const PlanStart& start,
                                                   std::int64_t now_ns, PlannerEvents& events);
  [[nodiscard]] runtime::Result<motion::CutPlan> plan_motion(const PlanInput& in,
                                                             const PlanStart& start) const;
  [[nodiscard]] PlannedTrajectory trajectory_of(const datethin_MetaParameters& meta,
                                                const PlanInput& in, const motion::CutPlan& plan,
                                                const PlanStart& start, std::int64_t now_ns) const;
  // The refusal of a task's first plan: rejected, a REJECTED outcome, the task ended.
  void refuse_task(const datethin_MetaParameters& meta, const runtime::Refusal& refusal,
                   const Eigen::Vector3d& goal_m, PlannerEvents& events);
  [[nodiscard]] datethin_TaskOutcome outcome_of(const datethin_MetaParameters& meta,
                                                datethin_TaskStatus status,
                                                const std::string& reason,
                                                const Eigen::Vector3d& goal_m) const;
  void end_task(std::uint64_t task_id, PlannerEvents& events);

  PlannerSettings settings_;
  motion::TdmpPlanner thinning_;
  motion::TdmpPlanner throwing_;
  Eigen::Vector3d home_tool_m_;
  std::chrono::nanoseconds dispose_grace_;  // after a task's outcome, before its Trajectory retires
  runtime::TaskBook<> tasks_;
  PlanChain chain_;
  std::map<std::uint64_t, motion::ReplanThrottle> throttles_;
  std::map<std::uint64_t, datethin_MetaParameters> pending_;  // re-plans waiting for their interval
  std::optional<ArmSnapshot> arm_;
  std::int64_t active_segment_start_ns_ = 0;  // when the arm's active task (re)started its clock
  std::map<std::uint64_t, Unwritten> unwritten_;  // the plans of the last call, by task
};

}  // namespace datethin::planner
