#pragma once
// tdmp-planner's node: MetaParameters and the latest ArmState in, Trajectory out; rejections as
// TaskOutcome (STAGE_PLANNER). The rules live in planner_logic.hpp and common/motion.

#include "planner_logic.hpp"

#include "datethin/dds/node.hpp"
#include "datethin/motion/cut_approach.hpp"
#include "datethin/motion/offline_plan.hpp"
#include "datethin/motion/tdmp.hpp"
#include "datethin/runtime/config.hpp"
#include "datethin/runtime/task_book.hpp"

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
};
PlannerSettings settings_from(const runtime::Config& config);

class PlannerNode {
 public:
  PlannerNode(dds::ServiceNode& node, const runtime::Config& config);

 private:
  struct ArmSnapshot {
    Eigen::Vector3d tool_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
    std::uint64_t active_task_id = 0;
  };

  void on_meta(const datethin_MetaParameters& meta);
  void on_arm_state(const datethin_ArmState& state);
  // Why an ArmState cannot be followed (dds::check_arm_state, joint limits, reach); nullopt if it
  // can.
  [[nodiscard]] std::optional<std::string> check_arm_state(const datethin_ArmState& state) const;
  void on_outcome(const datethin_TaskOutcome& outcome);
  void on_cancel(const datethin_TaskCancel& cancel);
  void tick();

  // A newer revision of a task that already has a trajectory: throttled re-plan.
  void revise(const datethin_MetaParameters& meta, const PlanInput& in,
              const PlanChain::Entry& entry);
  // Plans from `start` and publishes; returns the reason on failure (empty on success).
  // `stroke_only`: a thinning re-plan inside the stroke (tau_s is the stroke left, no approach).
  std::string plan_and_publish(const datethin_MetaParameters& meta, const PlanInput& in,
                               const Eigen::Vector3d& start_m,
                               const Eigen::Vector3d& start_velocity_mps, double tau_s,
                               bool replanned, bool stroke_only = false);
  void publish_outcome(const datethin_MetaParameters& meta, datethin_TaskStatus status,
                       const std::string& reason, const Eigen::Vector3d& goal_m);
  void end_task(std::uint64_t task_id);

  dds::ServiceNode& node_;
  PlannerSettings settings_;
  motion::TdmpPlanner thinning_;
  motion::TdmpPlanner throwing_;
  Eigen::Vector3d home_tool_m_;
  std::chrono::nanoseconds
      dispose_grace_;  // after a task's outcome, before its Trajectory is retired
  runtime::TaskBook<> tasks_;
  PlanChain chain_;
  std::map<std::uint64_t, motion::ReplanThrottle> throttles_;
  std::map<std::uint64_t, datethin_MetaParameters> pending_;  // re-plans waiting for their interval
  std::optional<ArmSnapshot> arm_;
  std::int64_t active_segment_start_ns_ = 0;  // when the arm's active task (re)started its clock
  std::vector<datethin_Waypoint> waypoints_;  // reused sample buffers
  std::vector<double> weights_;

  // Declared after node_: destroyed before it.
  dds::Reader<datethin_MetaParameters> meta_reader_;
  dds::Reader<datethin_ArmState> arm_reader_;
  dds::Reader<datethin_TaskOutcome> outcome_reader_;
  dds::Reader<datethin_TaskCancel> cancel_reader_;
  dds::Writer<datethin_Trajectory> trajectory_writer_;
  dds::Writer<datethin_TaskOutcome> outcome_writer_;
};

}  // namespace datethin::planner
