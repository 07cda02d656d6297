#include "planner_node.hpp"

#include "datethin/dds/checks.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/robot/hp6.hpp"
#include "datethin/runtime/log.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdio>

#ifndef DATETHIN_MOTION_DATA_DIR
#error "DATETHIN_MOTION_DATA_DIR must name common/motion/data"
#endif

namespace datethin::planner {

namespace {
Eigen::Vector3d vec(const datethin_Vector3& v) {
  return {v.x, v.y, v.z};
}
datethin_Vector3 to_idl(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
datethin_Quaternion to_idl(const Eigen::Quaterniond& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}
// Farther than this from the typical throw's first point, a refused throw names the throwing start.
constexpr double kThrowStartToleranceM = 0.05;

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
  s.dt_s = c.number("dt_s");
  s.settle_s = c.number("settle_s");
  s.rules.thinning_tau_s = c.number("thinning_tau_s");
  s.rules.throwing_tau_s = c.number("throwing_tau_s");
  s.rules.goal_consistency_m = c.number("goal_consistency_m");
  s.replan_min_goal_shift_m = c.number("replan_min_goal_shift_m");
  s.replan_min_interval_s = c.number("replan_min_interval_s");
  s.replan_min_tau_s = c.number("replan_min_tau_s");
  s.keep_out.rachis_length_m = c.number("keepout_rachis_length_m");
  s.keep_out.rachis_radius_m = c.number("keepout_rachis_radius_m");
  s.keep_out.bunch_radius_m = c.number("keepout_bunch_radius_m");
  s.keep_out.bunch_end_clearance_m = c.number("keepout_bunch_end_clearance_m");
  s.keep_out.goal_clearance_m = c.number("keepout_goal_clearance_m");
  s.cut.offset_m = c.number("cut_offset_m");
  s.cut.stroke_s = c.number("cut_stroke_s");
  s.cut.dwell_s = c.number("cut_dwell_s");
  s.cut.retreat_s = c.number("cut_retreat_s");
  s.workspace.min_radius_m = c.number("workspace_min_radius_m");
  s.workspace.max_radius_m = c.number("workspace_max_radius_m");
  s.workspace.min_height_m = c.number("workspace_min_height_m");
  s.workspace.max_height_m = c.number("workspace_max_height_m");
  s.arm_id = c.string("arm_id");
  if (s.workspace.min_radius_m >= s.workspace.max_radius_m) {
    throw runtime::ConfigError("workspace_min_radius_m must be below workspace_max_radius_m");
  }
  if (s.rules.min_tau_s < s.dt_s) s.rules.min_tau_s = s.dt_s;
  return s;
}

PlannerNode::PlannerNode(dds::ServiceNode& node, const runtime::Config& config)
    : node_(node),
      settings_(settings_from(config)),
      thinning_(load_planner("typical_thinning", settings_.typical_thinning_path)),
      throwing_(load_planner("typical_throwing", settings_.typical_throwing_path)),
      home_tool_m_(robot::Hp6Kinematics().forward(robot::JointVector::Zero()).translation()),
      dispose_grace_(std::chrono::nanoseconds(
          static_cast<std::int64_t>(config.number("dispose_grace_s") * 1e9))),
      meta_reader_(node.participant()),
      arm_reader_(node.participant()),
      outcome_reader_(node.participant()),
      cancel_reader_(node.participant()),
      trajectory_writer_(node.participant()),
      outcome_writer_(node.participant()) {
  node_.subscribe<datethin_MetaParameters>(meta_reader_,
                                           [this](const auto& s) { on_meta(*s.data); });
  node_.subscribe<datethin_ArmState>(arm_reader_, [this](const auto& s) { on_arm_state(*s.data); });
  node_.subscribe<datethin_TaskOutcome>(outcome_reader_,
                                        [this](const auto& s) { on_outcome(*s.data); });
  node_.subscribe<datethin_TaskCancel>(cancel_reader_,
                                       [this](const auto& s) { on_cancel(*s.data); });
  // Throttled re-plans become due on the runtime clock; 20 Hz wall is finer than any sane interval.
  node_.every(std::chrono::milliseconds(50), [this] { tick(); });
  node_.log().info("\"planner ready\" typical_thinning={} typical_throwing={} dt_s={} arm_id={}",
                   runtime::quoted(settings_.typical_thinning_path),
                   runtime::quoted(settings_.typical_throwing_path), settings_.dt_s,
                   runtime::quoted(settings_.arm_id));
}

void PlannerNode::on_meta(const datethin_MetaParameters& m) {
  if (!node_.owns(m.task_id)) return;  // another planner instance's partition
  const std::optional<std::uint32_t> newest = tasks_.newest(m.task_id);
  const runtime::RevisionVerdict verdict = tasks_.offer(m.task_id, m.revision);
  if (verdict == runtime::RevisionVerdict::cancelled) {
    publish_outcome(m, datethin_STATUS_CANCELLED, "cancelled before planning", vec(m.goal_m));
    end_task(m.task_id);
    return;
  }
  // Stale and duplicate revisions are ignored: the newer (or this same) one is in hand.
  if (const auto refused = runtime::revision_rejection(verdict, m.task_id, m.revision, newest)) {
    node_.reject("MetaParameters", *refused);
    return;
  }
  const PlanInput in = interpret(m, settings_.rules, settings_.keep_out);
  const PlanChain::Entry* entry = chain_.find(m.task_id);
  if (!in.ok()) {
    node_.reject("MetaParameters", "task " + std::to_string(m.task_id) + ": " + in.rejection);
    // A task already under way keeps its plan: a bad newer revision must not end it twice.
    if (entry == nullptr) {
      publish_outcome(m, datethin_STATUS_REJECTED, in.rejection, vec(m.goal_m));
      end_task(m.task_id);
    }
    return;
  }
  if (entry != nullptr) {
    revise(m, in, *entry);
    return;
  }
  const std::optional<Eigen::Vector3d> arm_tool = arm_ ? std::optional(arm_->tool_m) : std::nullopt;
  const Eigen::Vector3d start = chain_.next_start(arm_tool, home_tool_m_);
  const std::string why = plan_and_publish(m, in, start, Eigen::Vector3d::Zero(), in.tau_s, false);
  if (!why.empty()) {
    node_.reject("MetaParameters", "task " + std::to_string(m.task_id) + ": " + why);
    publish_outcome(m, datethin_STATUS_REJECTED, why, in.goal_m);
    end_task(m.task_id);
  }
}

void PlannerNode::revise(const datethin_MetaParameters& m, const PlanInput& in,
                         const PlanChain::Entry& entry) {
  pending_.erase(m.task_id);
  if ((in.goal_m - entry.goal_m).norm() <= settings_.replan_min_goal_shift_m) {
    node_.add_to_counter("replan.skipped_small_shift");
    node_.log().debug(
        "\"re-plan skipped\" task_id={} revision={} reason=\"goal moved less than the minimum\"",
        m.task_id, m.revision);
    return;
  }
  auto throttle = throttles_.find(m.task_id);
  if (throttle != throttles_.end() &&
      !throttle->second.should_replan(node_.clock().now_s(), in.goal_m)) {
    pending_.insert_or_assign(m.task_id, m);  // newest waits for the interval (tick)
    node_.add_to_counter("replan.deferred");
    return;
  }
  std::string why;
  const bool active = arm_ && arm_->active_task_id == m.task_id;
  if (active) {
    // Mid-motion: continue from the arm's tool position and velocity over what is left of tau.
    const double elapsed_s =
        static_cast<double>(node_.clock().now_ns() - active_segment_start_ns_) * 1e-9;
    if (in.kind == datethin_TASK_THINNING && elapsed_s >= entry.tau_s) {
      if (elapsed_s >= entry.stroke_end_s) {
        // The blade is at the cut point (dwell) or retreating: that runs to its end.
        node_.add_to_counter("replan.skipped_cut_under_way");
        node_.log().debug("\"re-plan skipped\" task_id={} revision={} reason=\"cut under way\"",
                          m.task_id, m.revision);
        return;
      }
      // In the stroke: a new stroke from where the tool is to the new cut point, no new approach.
      const double stroke_s =
          std::max(0.5 * settings_.cut.stroke_s, entry.stroke_end_s - elapsed_s);
      why = plan_and_publish(m, in, arm_->tool_m, arm_->velocity_mps, stroke_s, true, true);
      if (why.empty()) {
        active_segment_start_ns_ = node_.clock().now_ns();
        node_.add_to_counter("replan.stroke");
      }
    } else {
      const double tau_s = std::max(settings_.replan_min_tau_s, entry.tau_s - elapsed_s);
      why = plan_and_publish(m, in, arm_->tool_m, arm_->velocity_mps, tau_s, true);
      if (why.empty()) active_segment_start_ns_ = node_.clock().now_ns();
    }
  } else {
    // Still queued on the arm: a fresh plan from where this task will start.
    why = plan_and_publish(m, in, entry.start_m, Eigen::Vector3d::Zero(), in.tau_s, false);
  }
  if (!why.empty()) {
    // The previous revision's trajectory stays in force; the task does not end here.
    node_.reject("MetaParameters", "task " + std::to_string(m.task_id) + " revision " +
                                       std::to_string(m.revision) + " not re-planned: " + why);
  } else {
    node_.add_to_counter("replan.published");
  }
}

std::string PlannerNode::plan_and_publish(const datethin_MetaParameters& m, const PlanInput& in,
                                          const Eigen::Vector3d& start_m,
                                          const Eigen::Vector3d& start_velocity_mps, double tau_s,
                                          bool replanned, bool stroke_only) {
  const bool thinning = in.kind == datethin_TASK_THINNING;
  // Thinning: the approach (tau_s) plus the stroke, the dwell and the retreat; then settle_s at
  // rest.
  const double motion_s =
      tau_s + settings_.settle_s +
      (thinning ? settings_.cut.stroke_s + settings_.cut.dwell_s + settings_.cut.retreat_s : 0.0);
  // (A stroke re-plan is shorter: its tau_s is the stroke, counted twice here; the bound holds.)
  if (motion_s / settings_.dt_s + 4.0 > static_cast<double>(datethin_MAX_WAYPOINTS)) {
    return "the motion needs more than MAX_WAYPOINTS waypoints at dt_s";
  }
  motion::CutPlan plan;
  if (thinning) {
    plan = plan_thinning(thinning_, in, start_m, start_velocity_mps, tau_s, settings_.dt_s,
                         settings_.settle_s, settings_.cut, settings_.workspace, stroke_only);
  } else {
    motion::PlanRequest request;
    request.start_m = start_m;
    request.goal_m = in.goal_m;
    request.tau_s = tau_s;
    request.dt_s = settings_.dt_s;
    request.start_velocity_mps = start_velocity_mps;
    request.tool_orientation = in.tool_orientation;
    request.settle_s = settings_.settle_s;
    static_cast<motion::PlanResult&>(plan) =
        motion::plan_and_check(throwing_, request, settings_.workspace, in.keep_out);
    // A throw is the typical throw carried onto (start, end point): from far away (the home pose)
    // the carried arc leaves the workspace. Say where throws start, so the operator knows the fix.
    const Eigen::Vector3d throw_start = throwing_.typical().start();
    if (!plan.ok && (start_m - throw_start).norm() > kThrowStartToleranceM) {
      plan.reason += fmt::format(
          " (the arm is {:.2f} m from the throwing start ({:.2f}, {:.2f}, {:.2f}) where the "
          "typical throw begins: move it there first, docs/throwing.md)",
          (start_m - throw_start).norm(), throw_start.x(), throw_start.y(), throw_start.z());
    }
  }
  if (!plan.ok) return plan.reason;

  const motion::Trajectory& traj = plan.trajectory;
  waypoints_.resize(traj.waypoints.size());
  for (std::size_t i = 0; i < traj.waypoints.size(); ++i) {
    const motion::Waypoint& w = traj.waypoints[i];
    waypoints_[i] = datethin_Waypoint{w.time_s, to_idl(w.position_m), to_idl(w.velocity_mps),
                                      to_idl(w.acceleration_mps2), to_idl(w.tool_orientation)};
  }
  const motion::Dmp::Weights& w = plan.dmp.weights();
  weights_.resize(static_cast<std::size_t>(w.size()));
  std::size_t k = 0;
  for (Eigen::Index axis = 0; axis < w.cols(); ++axis) {
    for (Eigen::Index i = 0; i < w.rows(); ++i) weights_[k++] = w(i, axis);  // axis-major
  }
  if (weights_.size() > datethin_MAX_DMP_WEIGHTS)
    return "DMP has more weights than MAX_DMP_WEIGHTS";

  datethin_Trajectory t{};
  t.task_id = m.task_id;
  t.revision = m.revision;
  t.kind = m.kind;
  t.bunch_id = m.bunch_id;
  dds::set_string(t.arm_id, settings_.arm_id);
  t.start_time_ns = node_.clock().now_ns();
  t.replanned = replanned;
  t.dt_s = traj.dt_s;
  t.goal_m = to_idl(in.goal_m);
  t.remaining_length_cm = m.remaining_length_cm;
  t.throw_angle_deg = m.throw_angle_deg;
  t.throw_height_m = m.throw_height_m;
  t.throw_radius_m = m.throw_radius_m;
  t.flight_model = m.flight_model;
  const motion::DmpConfig& dc = plan.dmp.config();
  // A stroke re-plan uses no DMP: formulation "none", no weights, tau_s the stroke.
  dds::set_string(t.dmp.formulation, stroke_only ? "none" : "hoffmann2009");
  t.dmp.alpha_z = dc.alpha_z;
  t.dmp.beta_z = dc.beta_z;
  t.dmp.alpha_x = dc.alpha_x;
  t.dmp.tau_s = tau_s;
  t.dmp.basis_count = stroke_only ? 0U : static_cast<std::uint32_t>(dc.basis_count);
  t.dmp.start_m = to_idl(start_m);
  // The DMP's own goal: for thinning the pre-cut point, where the TDMP segment ends.
  t.dmp.goal_m = to_idl(thinning ? plan.pre_cut_m : in.goal_m);
  dds::borrow(t.dmp.weights, weights_.data(), weights_.size());
  dds::borrow(t.waypoints, waypoints_.data(), waypoints_.size());
  t.capture_time_ns = m.capture_time_ns;
  if (!node_.publish(trajectory_writer_, t)) return "trajectory write failed";

  chain_.published({m.task_id, m.revision, start_m, in.goal_m, traj.waypoints.back().position_m,
                    stroke_only ? 0.0 : tau_s, plan.stroke_end_s, t.start_time_ns});
  auto [it, inserted] = throttles_.try_emplace(m.task_id, settings_.replan_min_goal_shift_m,
                                               settings_.replan_min_interval_s);
  it->second.planned(node_.clock().now_s(), in.goal_m);
  const Eigen::Vector3d& end = traj.waypoints.back().position_m;
  node_.log().info(
      "\"trajectory\" task_id={} revision={} replanned={} waypoints={} tau_s={:.3f} "
      "start=({:.3f},{:.3f},{:.3f}) "
      "goal=({:.3f},{:.3f},{:.3f}) end=({:.3f},{:.3f},{:.3f})",
      m.task_id, m.revision, replanned, waypoints_.size(), tau_s, start_m.x(), start_m.y(),
      start_m.z(), in.goal_m.x(), in.goal_m.y(), in.goal_m.z(), end.x(), end.y(), end.z());
  return {};
}

void PlannerNode::publish_outcome(const datethin_MetaParameters& m, datethin_TaskStatus status,
                                  const std::string& reason, const Eigen::Vector3d& goal_m) {
  datethin_TaskOutcome o{};
  o.task_id = m.task_id;
  o.revision = m.revision;
  o.kind = m.kind;
  o.status = status;
  o.stage = datethin_STAGE_PLANNER;
  dds::set_string(o.reason, reason);
  o.bunch_id = m.bunch_id;
  dds::set_string(o.arm_id, settings_.arm_id);
  o.goal_m = to_idl(goal_m.allFinite() ? goal_m : Eigen::Vector3d::Zero());
  o.planned_remaining_length_cm =
      std::isfinite(m.remaining_length_cm) ? m.remaining_length_cm : 0.0;
  o.fruits_left = -1;
  o.fruits_target = -1;
  o.capture_time_ns = m.capture_time_ns;
  (void)node_.publish(outcome_writer_, o);
}

std::optional<std::string> PlannerNode::check_arm_state(const datethin_ArmState& s) const {
  if (auto why = dds::check_arm_state(s)) return why;
  // The arm's own limits: joints inside their range (and speed, with room for the follower's
  // rounding), the tool within reach of the shoulder (with the same room).
  constexpr double kLimitMargin = 1.1;
  const robot::JointLimits limits = robot::hp6_default_joint_limits();
  const robot::JointVector speed = robot::hp6_default_speed_limits();
  runtime::Validator v;
  for (int j = 0; j < robot::kJointCount; ++j) {
    const std::string index = "[" + std::to_string(j) + "]";
    v.in_range("joint_position_rad" + index, s.joint_position_rad[j], limits.lower_rad[j],
               limits.upper_rad[j])
        .in_range("joint_velocity_rad_s" + index, s.joint_velocity_rad_s[j],
                  -kLimitMargin * speed[j], kLimitMargin * speed[j]);
  }
  if (!v.ok()) return v.rejection()->reason;
  const double reach_m = kLimitMargin * settings_.workspace.max_radius_m;
  const double from_shoulder_m =
      (vec(s.tool_pose.position_m) - settings_.workspace.shoulder_m).norm();
  if (from_shoulder_m > reach_m) {
    return fmt::format(
        "tool_pose.position_m is {:.3f} m from the shoulder, beyond the reach {:.3f} m",
        from_shoulder_m, reach_m);
  }
  return std::nullopt;
}

void PlannerNode::on_arm_state(const datethin_ArmState& s) {
  if (!settings_.arm_id.empty() && dds::get_string(s.arm_id) != settings_.arm_id) return;
  if (const auto why = check_arm_state(s)) {
    node_.reject("ArmState", *why);
    return;
  }
  ArmSnapshot snap;
  snap.tool_m = vec(s.tool_pose.position_m);
  snap.velocity_mps = vec(s.tool_velocity_m_s);
  snap.active_task_id = s.active_task_id;
  if (!arm_ || arm_->active_task_id != snap.active_task_id)
    active_segment_start_ns_ = node_.clock().now_ns();
  arm_ = snap;
}

void PlannerNode::on_outcome(const datethin_TaskOutcome& o) {
  end_task(o.task_id);
}

void PlannerNode::on_cancel(const datethin_TaskCancel& c) {
  if (runtime::is_reserved_task_id(c.task_id)) {
    node_.reject("TaskCancel", std::string(runtime::kReservedTaskIdReason));
    return;
  }
  if (!node_.owns(c.task_id)) return;
  pending_.erase(c.task_id);
  // An open task ends here (the arm publishes the CANCELLED outcome of a planned task and its
  // Trajectory is disposed then); one not seen yet is remembered, and its MetaParameters, if it
  // comes, ends as cancelled.
  if (tasks_.cancel(c.task_id)) tasks_.end(c.task_id);
}

void PlannerNode::end_task(std::uint64_t task_id) {
  if (chain_.find(task_id) != nullptr) {
    node_.retire(trajectory_writer_, task_id, dispose_grace_,
                 dds::ServiceNode::Retire::dispose_and_unregister);
  }
  tasks_.end(task_id);
  chain_.ended(task_id);
  throttles_.erase(task_id);
  pending_.erase(task_id);
}

void PlannerNode::tick() {
  const double now_s = node_.clock().now_s();
  for (auto it = pending_.begin(); it != pending_.end();) {
    const auto throttle = throttles_.find(it->first);
    const PlanChain::Entry* entry = chain_.find(it->first);
    if (entry == nullptr || throttle == throttles_.end()) {
      it = pending_.erase(it);
      continue;
    }
    const PlanInput in = interpret(it->second, settings_.rules, settings_.keep_out);
    if (!throttle->second.should_replan(now_s, in.goal_m)) {
      ++it;
      continue;
    }
    const datethin_MetaParameters meta = it->second;
    it = pending_.erase(it);
    revise(meta, in, *entry);
  }
  node_.set_counter("tasks.open", chain_.size());
}

}  // namespace datethin::planner
