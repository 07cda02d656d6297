#include "planner_policy.hpp"

#include "datethin/dds/checks.hpp"
#include "datethin/dds/geometry.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/dds/task_outcome.hpp"
#include "datethin/motion/offline_plan.hpp"
#include "datethin/robot/hp6.hpp"
#include "datethin/runtime/validate.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <utility>

#ifndef DATETHIN_MOTION_DATA_DIR
#error "DATETHIN_MOTION_DATA_DIR must name common/motion/data"
#endif

namespace datethin::planner {

namespace {
// Farther than this from the typical throw's first point, a refused throw names the throwing start.
constexpr double kThrowStartToleranceM = 0.05;

runtime::Refusal planner_refusal(runtime::RefusalCode code, std::string reason) {
  return {runtime::Stage::planner, code, std::move(reason)};
}

// A newer revision not re-planned: the previous revision's trajectory stays in force.
dds::InputRefusal not_replanned(const datethin_MetaParameters& m, const runtime::Refusal& why) {
  return {"MetaParameters",
          why.with_reason("task " + std::to_string(m.task_id) + " revision " +
                          std::to_string(m.revision) + " not re-planned: " + why.reason())};
}

motion::TdmpPlanner load_planner(const std::string& key, const std::string& path) {
  try {
    return motion::TdmpPlanner(motion::load_typical_trajectory(path));
  } catch (const std::exception& e) {
    throw runtime::ConfigError(key + ": " + e.what());
  }
}
}  // namespace

runtime::ConfigSchema config_schema() {
  const std::string data = DATETHIN_MOTION_DATA_DIR;
  return runtime::ConfigSchema()
      .string("typical_thinning", data + "/thinning_approach.csv",
              "typical trajectory (CSV t,x,y,z) for thinning")
      .string("typical_throwing", data + "/throw.csv",
              "typical trajectory (CSV t,x,y,z) for throwing")
      .number("dt_s", 0.01, "waypoint spacing in seconds", 0.001, 0.1)
      .number("settle_s", 0.3, "waypoints past tau so the DMP settles on the goal", 0.0, 5.0)
      .number("thinning_tau_s", 2.0, "thinning duration when MetaParameters.duration_s is 0", 0.2,
              20.0)
      .number("throwing_tau_s", 5.0, "throwing duration when MetaParameters.duration_s is 0", 0.2,
              20.0)
      .number("replan_min_goal_shift_m", 0.01,
              "a newer revision re-plans only if its goal moved more than this", 0.0, 1.0)
      .number("replan_min_interval_s", 0.2,
              "at most one re-plan per task per this many seconds (runtime clock)", 0.0, 60.0)
      .number("replan_min_tau_s", 0.5, "shortest duration of a re-planned remainder", 0.05, 20.0)
      .number("goal_consistency_m", 0.01, "allowed |goal - (bundling point + L * cut direction)|",
              0.0, 1.0)
      .number("keepout_rachis_length_m", 0.5,
              "rachis capsule length from the bundling point away from the bunch", 0.0, 5.0)
      .number("keepout_rachis_radius_m", 0.04, "rachis capsule radius", 0.0, 1.0)
      .number("keepout_bunch_radius_m", 0.06, "radius of the kept-strands capsule", 0.0, 1.0)
      .number("keepout_bunch_end_clearance_m", 0.08,
              "the kept-strands capsule ends this short of the cut point", 0.0, 1.0)
      .number("keepout_goal_clearance_m", 0.05,
              "waypoints this close to the goal are exempt (final stroke)", 0.0, 1.0)
      .number("cut_offset_m", 0.12,
              "pre-cut point: this far from the cut point, in the cut plane, on the arm's side",
              0.01, 1.0)
      .number("cut_stroke_s", 0.5, "final stroke from the pre-cut point into the cut point", 0.01,
              5.0)
      .number("cut_dwell_s", 0.1,
              "at rest on the cut point while the blade closes (the cut is at its end)", 0.0, 5.0)
      .number("cut_retreat_s", 0.5, "retreat from the cut point back to the pre-cut point", 0.01,
              5.0)
      .number("workspace_min_radius_m", 0.25, "workspace shell inner radius about the shoulder",
              0.0, 5.0)
      .number("workspace_max_radius_m", 1.45, "workspace shell outer radius about the shoulder",
              0.0, 5.0)
      .number("workspace_min_height_m", 0.05, "lowest tool height", -5.0, 5.0)
      .number("workspace_max_height_m", 2.2, "highest tool height", -5.0, 10.0)
      .string("arm_id", "",
              "follow only this arm's ArmState and address Trajectory to it (empty: any arm)")
      .number("dispose_grace_s", runtime::limits::kDefaultDisposeGraceS,
              "wall seconds after a task's outcome before its Trajectory is disposed (arm-sim's "
              "restart quarantine waits for it)",
              0.0, runtime::limits::kMaxDisposeGraceS);
}

PlannerSettings settings_from(const runtime::Config& c) {
  PlannerSettings s;
  s.typical_thinning_path = c.string("typical_thinning");
  s.typical_throwing_path = c.string("typical_throwing");
  s.arm_id = c.string("arm_id");
  c.read_numbers({{"dt_s", s.dt_s},
                  {"settle_s", s.settle_s},
                  {"replan_min_goal_shift_m", s.replan_min_goal_shift_m},
                  {"replan_min_interval_s", s.replan_min_interval_s},
                  {"replan_min_tau_s", s.replan_min_tau_s},
                  {"dispose_grace_s", s.dispose_grace_s}});
  c.read_numbers({{"thinning_tau_s", s.rules.thinning_tau_s},
                  {"throwing_tau_s", s.rules.throwing_tau_s},
                  {"goal_consistency_m", s.rules.goal_consistency_m}});
  c.read_numbers({{"keepout_rachis_length_m", s.keep_out.rachis_length_m},
                  {"keepout_rachis_radius_m", s.keep_out.rachis_radius_m},
                  {"keepout_bunch_radius_m", s.keep_out.bunch_radius_m},
                  {"keepout_bunch_end_clearance_m", s.keep_out.bunch_end_clearance_m},
                  {"keepout_goal_clearance_m", s.keep_out.goal_clearance_m}});
  c.read_numbers({{"cut_offset_m", s.cut.offset_m},
                  {"cut_stroke_s", s.cut.stroke_s},
                  {"cut_dwell_s", s.cut.dwell_s},
                  {"cut_retreat_s", s.cut.retreat_s}});
  c.read_numbers({{"workspace_min_radius_m", s.workspace.min_radius_m},
                  {"workspace_max_radius_m", s.workspace.max_radius_m},
                  {"workspace_min_height_m", s.workspace.min_height_m},
                  {"workspace_max_height_m", s.workspace.max_height_m}});
  if (s.workspace.min_radius_m >= s.workspace.max_radius_m) {
    throw runtime::ConfigError("workspace_min_radius_m must be below workspace_max_radius_m");
  }
  if (s.rules.min_tau_s < s.dt_s) s.rules.min_tau_s = s.dt_s;
  return s;
}

PlannerLogic::PlannerLogic(PlannerSettings settings)
    : settings_(std::move(settings)),
      thinning_(load_planner("typical_thinning", settings_.typical_thinning_path)),
      throwing_(load_planner("typical_throwing", settings_.typical_throwing_path)),
      home_tool_m_(robot::Hp6Kinematics().forward(robot::JointVector::Zero()).translation()),
      dispose_grace_(
          std::chrono::nanoseconds(static_cast<std::int64_t>(settings_.dispose_grace_s * 1e9))) {}

PlannerEvents PlannerLogic::on_meta(const datethin_MetaParameters& m, std::int64_t now_ns) {
  unwritten_.clear();
  PlannerEvents events;
  const std::optional<std::uint32_t> newest = tasks_.newest(m.task_id);
  const runtime::RevisionVerdict verdict = tasks_.offer(m.task_id, m.revision);
  if (verdict == runtime::RevisionVerdict::cancelled) {
    events.outcomes.push_back(outcome_of(m, datethin_STATUS_CANCELLED, "cancelled before planning",
                                         dds::to_eigen(m.goal_m)));
    end_task(m.task_id, events);
    return events;
  }
  // Stale and duplicate revisions are ignored: the newer (or this same) one is in hand.
  if (auto refused = runtime::revision_refusal(runtime::Stage::planner, verdict, m.task_id,
                                               m.revision, newest)) {
    events.rejections.emplace_back("MetaParameters", std::move(*refused));
    return events;
  }
  const runtime::Result<PlanInput> in = interpret(m, settings_.rules, settings_.keep_out);
  const PlanChain::Entry* entry = chain_.find(m.task_id);
  if (!in) {
    // A task already under way keeps its plan: a bad newer revision must not end it twice.
    if (entry == nullptr) {
      refuse_task(m, in.refusal(), dds::to_eigen(m.goal_m), events);
    } else {
      events.rejections.emplace_back(
          "MetaParameters", in.refusal().with_reason("task " + std::to_string(m.task_id) + ": " +
                                                     in.refusal().reason()));
    }
    return events;
  }
  if (entry != nullptr) {
    revise(m, *in, *entry, now_ns, events);
  } else {
    plan_first(m, *in, now_ns, events);
  }
  return events;
}

void PlannerLogic::plan_first(const datethin_MetaParameters& m, const PlanInput& in,
                              std::int64_t now_ns, PlannerEvents& events) {
  const std::optional<Eigen::Vector3d> arm_tool = arm_ ? std::optional(arm_->tool_m) : std::nullopt;
  PlanStart start;
  start.position_m = chain_.next_start(arm_tool, home_tool_m_);
  start.tau_s = in.tau_s;
  if (const auto refused = plan_and_publish(m, in, start, now_ns, events))
    refuse_task(m, *refused, in.goal_m, events);
}

void PlannerLogic::revise(const datethin_MetaParameters& m, const PlanInput& in,
                          const PlanChain::Entry& entry, std::int64_t now_ns,
                          PlannerEvents& events) {
  pending_.erase(m.task_id);
  if ((in.goal_m - entry.goal_m).norm() <= settings_.replan_min_goal_shift_m) {
    events.counters.emplace_back("replan.skipped_small_shift");
    events.logs.push_back(
        {LogLine::Level::debug,
         fmt::format("\"re-plan skipped\" task_id={} revision={} reason=\"goal moved less than "
                     "the minimum\"",
                     m.task_id, m.revision)});
    return;
  }
  const double now_s = static_cast<double>(now_ns) * 1e-9;
  auto throttle = throttles_.find(m.task_id);
  if (throttle != throttles_.end() && !throttle->second.should_replan(now_s, in.goal_m)) {
    pending_.insert_or_assign(m.task_id, m);  // newest waits for the interval (tick)
    events.counters.emplace_back("replan.deferred");
    return;
  }
  std::optional<runtime::Refusal> refused;
  if (arm_ && arm_->active_task_id == m.task_id) {
    const runtime::Result<bool> replanned = revise_active(m, in, entry, now_ns, events);
    if (replanned && !*replanned) return;
    if (!replanned) refused = replanned.refusal();
  } else {
    // Still queued on the arm: a fresh plan from where this task will start.
    PlanStart start;
    start.position_m = entry.start_m;
    start.tau_s = in.tau_s;
    refused = plan_and_publish(m, in, start, now_ns, events);
  }
  if (refused) {
    // The task does not end here.
    events.rejections.push_back(not_replanned(m, *refused));
  } else {
    events.trajectories.back().counters.emplace_back("replan.published");
  }
}

runtime::Result<bool> PlannerLogic::revise_active(const datethin_MetaParameters& m,
                                                  const PlanInput& in,
                                                  const PlanChain::Entry& entry,
                                                  std::int64_t now_ns, PlannerEvents& events) {
  // Mid-motion: continue from the arm's tool position and velocity over what is left of tau.
  const double elapsed_s = static_cast<double>(now_ns - active_segment_start_ns_) * 1e-9;
  PlanStart start;
  start.position_m = arm_->tool_m;
  start.velocity_mps = arm_->velocity_mps;
  start.replanned = true;
  const bool in_cut = in.kind == datethin_TASK_THINNING && elapsed_s >= entry.tau_s;
  if (in_cut && elapsed_s >= entry.stroke_end_s) {
    // The blade is at the cut point (dwell) or retreating: that runs to its end.
    events.counters.emplace_back("replan.skipped_cut_under_way");
    events.logs.push_back(
        {LogLine::Level::debug,
         fmt::format("\"re-plan skipped\" task_id={} revision={} reason=\"cut under way\"",
                     m.task_id, m.revision)});
    return false;
  }
  if (in_cut) {
    // In the stroke: a new stroke from where the tool is to the new cut point, no new approach.
    start.tau_s = std::max(0.5 * settings_.cut.stroke_s, entry.stroke_end_s - elapsed_s);
    start.stroke_only = true;
  } else {
    start.tau_s = std::max(settings_.replan_min_tau_s, entry.tau_s - elapsed_s);
  }
  if (auto refused = plan_and_publish(m, in, start, now_ns, events)) return std::move(*refused);
  unwritten_[m.task_id].previous_segment_start_ns = active_segment_start_ns_;
  active_segment_start_ns_ = now_ns;
  if (start.stroke_only) events.trajectories.back().counters.emplace_back("replan.stroke");
  return true;
}

std::optional<runtime::Refusal> PlannerLogic::plan_and_publish(const datethin_MetaParameters& m,
                                                               const PlanInput& in,
                                                               const PlanStart& start,
                                                               std::int64_t now_ns,
                                                               PlannerEvents& events) {
  const bool thinning = in.kind == datethin_TASK_THINNING;
  // Thinning: the approach (tau_s) plus the stroke, the dwell and the retreat; then settle_s at
  // rest.
  const double motion_s =
      start.tau_s + settings_.settle_s +
      (thinning ? settings_.cut.stroke_s + settings_.cut.dwell_s + settings_.cut.retreat_s : 0.0);
  // (A stroke re-plan is shorter: its tau_s is the stroke, counted twice here; the bound holds.)
  if (motion_s / settings_.dt_s + 4.0 > static_cast<double>(datethin_MAX_WAYPOINTS)) {
    return planner_refusal(runtime::RefusalCode::plan_failed,
                           "the motion needs more than MAX_WAYPOINTS waypoints at dt_s");
  }
  const runtime::Result<motion::CutPlan> plan = plan_motion(in, start);
  if (!plan) return plan.refusal();
  PlannedTrajectory planned = trajectory_of(m, in, *plan, start, now_ns);
  if (planned.dmp_weights.size() > datethin_MAX_DMP_WEIGHTS) {
    return planner_refusal(runtime::RefusalCode::plan_failed,
                           "DMP has more weights than MAX_DMP_WEIGHTS");
  }

  Unwritten undo;
  undo.meta = m;
  undo.goal_m = in.goal_m;
  if (const PlanChain::Entry* previous = chain_.find(m.task_id)) undo.previous_entry = *previous;
  if (const auto t = throttles_.find(m.task_id); t != throttles_.end())
    undo.previous_throttle = t->second;
  unwritten_.insert_or_assign(m.task_id, undo);

  const motion::Trajectory& traj = plan->trajectory;
  chain_.published({m.task_id, m.revision, start.position_m, in.goal_m,
                    traj.waypoints.back().position_m, start.stroke_only ? 0.0 : start.tau_s,
                    plan->stroke_end_s, now_ns});
  auto [it, inserted] = throttles_.try_emplace(m.task_id, settings_.replan_min_goal_shift_m,
                                               settings_.replan_min_interval_s);
  it->second.planned(static_cast<double>(now_ns) * 1e-9, in.goal_m);
  events.trajectories.push_back(std::move(planned));
  return std::nullopt;
}

runtime::Result<motion::CutPlan> PlannerLogic::plan_motion(const PlanInput& in,
                                                           const PlanStart& start) const {
  if (in.kind == datethin_TASK_THINNING) {
    return plan_thinning(thinning_, in, start.position_m, start.velocity_mps, start.tau_s,
                         settings_.dt_s, settings_.settle_s, settings_.cut, settings_.workspace,
                         start.stroke_only);
  }
  motion::PlanRequest request;
  request.start_m = start.position_m;
  request.goal_m = in.goal_m;
  request.tau_s = start.tau_s;
  request.dt_s = settings_.dt_s;
  request.start_velocity_mps = start.velocity_mps;
  request.tool_orientation = in.tool_orientation;
  request.settle_s = settings_.settle_s;
  runtime::Result<motion::Plan> thrown =
      motion::plan_and_check(throwing_, request, settings_.workspace, in.keep_out);
  if (thrown) {
    motion::CutPlan plan;
    static_cast<motion::Plan&>(plan) = std::move(*thrown);
    return plan;
  }
  // A throw is the typical throw carried onto (start, end point): from far away (the home pose)
  // the carried arc leaves the workspace. Say where throws start, so the operator knows the fix.
  const Eigen::Vector3d throw_start = throwing_.typical().start();
  const double from_throw_start_m = (start.position_m - throw_start).norm();
  if (from_throw_start_m <= kThrowStartToleranceM) return thrown.refusal();
  return thrown.refusal().with_reason(
      thrown.refusal().reason() +
      fmt::format(" (the arm is {:.2f} m from the throwing start ({:.2f}, {:.2f}, {:.2f}) where "
                  "the typical throw begins: move it there first, docs/throwing.md)",
                  from_throw_start_m, throw_start.x(), throw_start.y(), throw_start.z()));
}

PlannedTrajectory PlannerLogic::trajectory_of(const datethin_MetaParameters& m, const PlanInput& in,
                                              const motion::CutPlan& plan, const PlanStart& start,
                                              std::int64_t now_ns) const {
  PlannedTrajectory p;
  const motion::Trajectory& traj = plan.trajectory;
  p.waypoints.reserve(traj.waypoints.size());
  for (const motion::Waypoint& w : traj.waypoints) {
    p.waypoints.push_back(
        datethin_Waypoint{w.time_s, dds::to_idl(w.position_m), dds::to_idl(w.velocity_mps),
                          dds::to_idl(w.acceleration_mps2), dds::to_idl(w.tool_orientation)});
  }
  const motion::Dmp::Weights& w = plan.dmp.weights();
  p.dmp_weights.reserve(static_cast<std::size_t>(w.size()));
  for (Eigen::Index axis = 0; axis < w.cols(); ++axis) {
    for (Eigen::Index i = 0; i < w.rows(); ++i) p.dmp_weights.push_back(w(i, axis));
  }
  datethin_Trajectory& t = p.sample;
  t.task_id = m.task_id;
  t.revision = m.revision;
  t.kind = m.kind;
  t.bunch_id = m.bunch_id;
  dds::set_string(t.arm_id, settings_.arm_id);
  t.start_time_ns = now_ns;
  t.replanned = start.replanned;
  t.dt_s = traj.dt_s;
  t.goal_m = dds::to_idl(in.goal_m);
  t.remaining_length_cm = m.remaining_length_cm;
  t.throw_angle_deg = m.throw_angle_deg;
  t.throw_height_m = m.throw_height_m;
  t.throw_radius_m = m.throw_radius_m;
  t.flight_model = m.flight_model;
  const motion::DmpConfig& dc = plan.dmp.config();
  // A stroke re-plan uses no DMP: formulation "none", no weights, tau_s the stroke.
  dds::set_string(t.dmp.formulation, start.stroke_only ? "none" : "hoffmann2009");
  t.dmp.alpha_z = dc.alpha_z;
  t.dmp.beta_z = dc.beta_z;
  t.dmp.alpha_x = dc.alpha_x;
  t.dmp.tau_s = start.tau_s;
  t.dmp.basis_count = start.stroke_only ? 0U : static_cast<std::uint32_t>(dc.basis_count);
  t.dmp.start_m = dds::to_idl(start.position_m);
  // The DMP's own goal: for thinning the pre-cut point, where the TDMP segment ends.
  t.dmp.goal_m = dds::to_idl(in.kind == datethin_TASK_THINNING ? plan.pre_cut_m : in.goal_m);
  t.capture_time_ns = m.capture_time_ns;
  const Eigen::Vector3d& s = start.position_m;
  const Eigen::Vector3d& g = in.goal_m;
  const Eigen::Vector3d& end = traj.waypoints.back().position_m;
  p.log_line = fmt::format(
      "\"trajectory\" task_id={} revision={} replanned={} waypoints={} tau_s={:.3f} "
      "start=({:.3f},{:.3f},{:.3f}) "
      "goal=({:.3f},{:.3f},{:.3f}) end=({:.3f},{:.3f},{:.3f})",
      m.task_id, m.revision, start.replanned, p.waypoints.size(), start.tau_s, s.x(), s.y(), s.z(),
      g.x(), g.y(), g.z(), end.x(), end.y(), end.z());
  return p;
}

PlannerEvents PlannerLogic::on_trajectory_not_written(std::uint64_t task_id) {
  PlannerEvents events;
  const auto it = unwritten_.find(task_id);
  if (it == unwritten_.end()) return events;
  const Unwritten undo = it->second;
  unwritten_.erase(it);
  if (undo.previous_entry) {
    chain_.published(*undo.previous_entry);
  } else {
    chain_.ended(task_id);
  }
  if (undo.previous_throttle) {
    throttles_.insert_or_assign(task_id, *undo.previous_throttle);
  } else {
    throttles_.erase(task_id);
  }
  if (undo.previous_segment_start_ns) active_segment_start_ns_ = *undo.previous_segment_start_ns;
  const runtime::Refusal why =
      planner_refusal(runtime::RefusalCode::plan_failed, "trajectory write failed");
  if (!undo.previous_entry) {
    refuse_task(undo.meta, why, undo.goal_m, events);
  } else {
    events.rejections.push_back(not_replanned(undo.meta, why));
  }
  return events;
}

void PlannerLogic::refuse_task(const datethin_MetaParameters& m, const runtime::Refusal& refusal,
                               const Eigen::Vector3d& goal_m, PlannerEvents& events) {
  events.rejections.emplace_back(
      "MetaParameters",
      refusal.with_reason("task " + std::to_string(m.task_id) + ": " + refusal.reason()));
  events.outcomes.push_back(outcome_of(m, datethin_STATUS_REJECTED, refusal.reason(), goal_m));
  end_task(m.task_id, events);
}

datethin_TaskOutcome PlannerLogic::outcome_of(const datethin_MetaParameters& m,
                                              datethin_TaskStatus status, const std::string& reason,
                                              const Eigen::Vector3d& goal_m) const {
  datethin_TaskOutcome o =
      dds::task_outcome(dds::head_of(m, status, datethin_STAGE_PLANNER, reason));
  dds::set_string(o.arm_id, settings_.arm_id);
  o.goal_m = dds::to_idl(goal_m.allFinite() ? goal_m : Eigen::Vector3d::Zero());
  o.planned_remaining_length_cm =
      std::isfinite(m.remaining_length_cm) ? m.remaining_length_cm : 0.0;
  o.fruits_left = -1;
  o.fruits_target = -1;
  return o;
}

std::optional<runtime::Refusal> PlannerLogic::check_arm_state(const datethin_ArmState& s) const {
  if (auto refused = dds::check_arm_state(s)) return refused;
  // The arm's own limits: joints inside their range (and speed, with room for the follower's
  // rounding), the tool within reach of the shoulder (with the same room).
  constexpr double kLimitMargin = 1.1;
  const robot::JointLimits limits = robot::hp6_default_joint_limits();
  const robot::JointVector speed = robot::hp6_default_speed_limits();
  runtime::Validator v(runtime::Stage::planner);
  for (int j = 0; j < robot::kJointCount; ++j) {
    const std::string index = "[" + std::to_string(j) + "]";
    v.in_range("joint_position_rad" + index, s.joint_position_rad[j], limits.lower_rad[j],
               limits.upper_rad[j])
        .in_range("joint_velocity_rad_s" + index, s.joint_velocity_rad_s[j],
                  -kLimitMargin * speed[j], kLimitMargin * speed[j]);
  }
  if (!v.ok()) return v.refusal();
  const double reach_m = kLimitMargin * settings_.workspace.max_radius_m;
  const double from_shoulder_m =
      (dds::to_eigen(s.tool_pose.position_m) - settings_.workspace.shoulder_m).norm();
  if (from_shoulder_m > reach_m) {
    return planner_refusal(
        runtime::RefusalCode::unreachable,
        fmt::format("tool_pose.position_m is {:.3f} m from the shoulder, beyond the reach {:.3f} m",
                    from_shoulder_m, reach_m));
  }
  return std::nullopt;
}

PlannerEvents PlannerLogic::on_arm_state(const datethin_ArmState& s, std::int64_t now_ns) {
  PlannerEvents events;
  if (!settings_.arm_id.empty() && dds::get_string(s.arm_id) != settings_.arm_id) return events;
  if (auto refused = check_arm_state(s)) {
    events.rejections.emplace_back("ArmState", std::move(*refused));
    return events;
  }
  ArmSnapshot snap;
  snap.tool_m = dds::to_eigen(s.tool_pose.position_m);
  snap.velocity_mps = dds::to_eigen(s.tool_velocity_m_s);
  snap.active_task_id = s.active_task_id;
  if (!arm_ || arm_->active_task_id != snap.active_task_id) active_segment_start_ns_ = now_ns;
  arm_ = snap;
  return events;
}

PlannerEvents PlannerLogic::on_outcome(const datethin_TaskOutcome& o) {
  PlannerEvents events;
  end_task(o.task_id, events);
  return events;
}

PlannerEvents PlannerLogic::on_cancel(const datethin_TaskCancel& c) {
  if (auto reserved = dds::reserved_id_refusal("TaskCancel", c.task_id, runtime::Stage::planner))
    return {.rejections = {std::move(*reserved)}};
  PlannerEvents events;
  pending_.erase(c.task_id);
  // An open task ends here (the arm publishes the CANCELLED outcome of a planned task and its
  // Trajectory is disposed then); one not seen yet is remembered, and its MetaParameters, if it
  // comes, ends as cancelled.
  if (tasks_.cancel(c.task_id)) tasks_.end(c.task_id);
  return events;
}

void PlannerLogic::end_task(std::uint64_t task_id, PlannerEvents& events) {
  if (chain_.find(task_id) != nullptr) events.retirements.push_back({task_id, dispose_grace_});
  tasks_.end(task_id);
  chain_.ended(task_id);
  throttles_.erase(task_id);
  pending_.erase(task_id);
}

PlannerEvents PlannerLogic::tick(std::int64_t now_ns) {
  unwritten_.clear();
  PlannerEvents events;
  const double now_s = static_cast<double>(now_ns) * 1e-9;
  for (auto it = pending_.begin(); it != pending_.end();) {
    const auto throttle = throttles_.find(it->first);
    const PlanChain::Entry* entry = chain_.find(it->first);
    if (entry == nullptr || throttle == throttles_.end()) {
      it = pending_.erase(it);
      continue;
    }
    // Accepted when it was deferred, so interpreted alike now.
    const runtime::Result<PlanInput> in =
        interpret(it->second, settings_.rules, settings_.keep_out);
    if (!in) {
      it = pending_.erase(it);
      continue;
    }
    if (!throttle->second.should_replan(now_s, in->goal_m)) {
      ++it;
      continue;
    }
    const datethin_MetaParameters meta = it->second;
    it = pending_.erase(it);
    revise(meta, *in, *entry, now_ns, events);
  }
  return events;
}

}  // namespace datethin::planner
