#pragma once
// The planner's bookkeeping and input rules, without DDS: which revision of a task counts, where
// the next plan starts, the keep-out volume a thinning task implies, and how MetaParameters turn
// into a plan request. PlannerNode wires these to topics.

#include "datethin.h"
#include "datethin/motion/cut_approach.hpp"
#include "datethin/motion/safety.hpp"
#include "datethin/motion/tdmp.hpp"
#include "datethin/runtime/refusal.hpp"
#include "datethin/runtime/validate.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace datethin::planner {

// The keep-out rule (docs/tdmp-planner.md). The bunch hangs from the bundling point along the cut
// direction; the rachis continues from the bundling point the other way, towards the tree. Two
// capsules are kept out of: the rachis, and the part of the strands that stays on the bunch after
// the cut (from the bundling point to `bunch_end_clearance_m` short of the cut point). The strands
// below the cut are what the cut removes, so the tool may pass through them; waypoints within
// `goal_clearance_m` of the cut point are exempt (the final stroke).
struct KeepOutRule {
  double rachis_length_m = 0.5;
  double rachis_radius_m = 0.04;
  double bunch_radius_m = 0.06;
  double bunch_end_clearance_m = 0.08;
  double goal_clearance_m = 0.05;

  [[nodiscard]] motion::KeepOut build(const Eigen::Vector3d& bundling_point_m,
                                      const Eigen::Vector3d& cut_direction,
                                      double remaining_length_m) const;
};

struct InputRules {
  double thinning_tau_s = 2.0;  // when MetaParameters.duration_s is 0
  double throwing_tau_s = 5.0;
  double min_tau_s = 0.2;
  double max_tau_s = 20.0;
  double max_remaining_length_cm = runtime::limits::kMaxRemainingLengthCm;
  double goal_consistency_m = 0.01;  // |goal - (bundling point + L * direction)| allowed
  double unit_tolerance = 0.01;      // | |cut_direction| - 1 | allowed
};

// What one accepted MetaParameters sample asks the planner to do.
struct PlanInput {
  datethin_TaskKind kind = datethin_TASK_THINNING;
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();         // thinning: the cut point
  Eigen::Vector3d cut_direction = Eigen::Vector3d::Zero();  // thinning: unit, the bunch axis
  double tau_s = 0.0;                       // thinning: the TDMP approach to the pre-cut point
  std::optional<motion::KeepOut> keep_out;  // thinning only
  Eigen::Quaterniond tool_orientation = Eigen::Quaterniond::Identity();
};

// Validates `meta` (finite, task id, kind, ranges, a unit cut direction, a goal that agrees with
// bundling point + L * direction) and derives the goal, duration, keep-out and tool orientation;
// else the refusal (Stage::planner). The workspace is checked when planning
// (motion::plan_and_check).
runtime::Result<PlanInput> interpret(const datethin_MetaParameters& meta, const InputRules& rules,
                                     const KeepOutRule& keep_out);

// The thinning motion for an accepted thinning input (docs/tdmp-planner.md, "The thinning
// motion"): the TDMP approach over tau_s from `start_m` to the pre-cut point on the arm's side
// (the side reference is the workspace's shoulder), the stroke into the cut point, the dwell, the
// retreat to the pre-cut point and settle_s at rest there; checked against the workspace and
// in.keep_out. `stroke_only` re-plans inside the stroke: tau_s is then what is left of it, and
// there is no approach. Precondition: in.kind is thinning.
runtime::Result<motion::CutPlan> plan_thinning(
    const motion::TdmpPlanner& planner, const PlanInput& in, const Eigen::Vector3d& start_m,
    const Eigen::Vector3d& start_velocity_mps, double tau_s, double dt_s, double settle_s,
    const motion::CutStroke& stroke, const motion::Workspace& workspace, bool stroke_only = false);

// The trajectories published and not yet ended, in publish order. One arm runs them one after
// the other, so a task planned behind others starts where the last of them ends.
class PlanChain {
 public:
  struct Entry {
    std::uint64_t task_id = 0;
    std::uint32_t revision = 0;
    Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();  // the cut point of a thinning task
    Eigen::Vector3d end_m =
        Eigen::Vector3d::Zero();  // the last waypoint (thinning: the retreat point)
    double tau_s = 0.0;           // the TDMP segment's duration (0: a stroke re-plan)
    double stroke_end_s = 0.0;    // thinning: the stroke reaches the cut point
    std::int64_t start_time_ns = 0;
  };
  // Replaces the entry of the same task in place (keeps its place), else appends.
  void published(const Entry& entry);
  void ended(std::uint64_t task_id);
  [[nodiscard]] const Entry* find(std::uint64_t task_id) const;
  // Start of a new task's plan: the end of the last published task still open, else the arm's
  // tool position, else `fallback_m` (the home tool position) before any ArmState arrived.
  [[nodiscard]] Eigen::Vector3d next_start(const std::optional<Eigen::Vector3d>& arm_tool_m,
                                           const Eigen::Vector3d& fallback_m) const;
  [[nodiscard]] std::size_t size() const { return entries_.size(); }

 private:
  std::vector<Entry> entries_;
};

}  // namespace datethin::planner
