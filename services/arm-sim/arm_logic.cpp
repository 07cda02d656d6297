#include "arm_logic.hpp"

#include "arm_checks.hpp"

#include "datethin/dds/checks.hpp"
#include "datethin/dds/geometry.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/dds/task_outcome.hpp"
#include "datethin/runtime/log.hpp"

#include <fmt/format.h>
#include <array>
#include <cmath>
#include <utility>

namespace datethin::armsim {

namespace {
// The IDL's names of the follower's modes and results, in the order robot::ArmMode and
// robot::TaskStatus declare theirs.
constexpr std::array kArmModes{datethin_ARM_IDLE, datethin_ARM_MOVING, datethin_ARM_HOLDING,
                               datethin_ARM_EMERGENCY_STOPPED};
constexpr std::array kTaskStatuses{datethin_STATUS_DONE, datethin_STATUS_FAILED,
                                   datethin_STATUS_CANCELLED};

datethin_ArmMode to_idl(robot::ArmMode mode) {
  return kArmModes.at(static_cast<std::size_t>(mode));
}

datethin_TaskStatus to_idl(robot::TaskStatus status) {
  return kTaskStatuses.at(static_cast<std::size_t>(status));
}

// What the arm keeps of a Trajectory. Unknown enums from the wire are not loaded as the enum type
// (check_trajectory refuses them).
TaskInfo task_info(const datethin_Trajectory& t) {
  TaskInfo info;
  info.task_id = t.task_id;
  info.revision = t.revision;
  info.kind = dds::enum_in_range(t.kind) ? t.kind : datethin_TASK_THINNING;
  info.bunch_id = t.bunch_id;
  info.goal_m = dds::to_eigen(t.goal_m);
  info.remaining_length_cm = t.remaining_length_cm;
  info.flight_model =
      dds::enum_in_range(t.flight_model) ? t.flight_model : datethin_FLIGHT_BALLISTIC;
  info.throw_angle_deg = t.throw_angle_deg;
  info.throw_radius_m = t.throw_radius_m;
  info.capture_time_ns = t.capture_time_ns;
  return info;
}

runtime::Refusal arm_refusal(runtime::RefusalCode code, std::string reason,
                             std::string counter = {}) {
  return {runtime::Stage::arm, code, std::move(reason), std::move(counter)};
}
}  // namespace

runtime::ConfigSchema config_schema() {
  return runtime::ConfigSchema()
      .number("control_rate_hz", 100.0, "control steps per simulated second", 1.0, 2000.0)
      .number("goal_tolerance_m", 0.002,
              "a task is done when the tool is this close to its last waypoint", 1e-5, 0.1)
      .number("settle_timeout_s", 1.0, "time after the trajectory's end allowed to reach the goal",
              0.0, 60.0)
      .number(
          "source_silence_s", 0.5,
          "hold when no Trajectory writer has been matched for this long (runtime clock; 0: never)",
          0.0, 600.0)
      .boolean("track_orientation", false, "IK on position and the waypoints' tool orientation")
      .integer("max_catch_up_steps", 50, "control steps run at once when the loop fell behind", 1,
               10000)
      .number("sim_clock_period_ms", 20.0,
              "wall time between SimClock samples when owning the clock", 1.0, 1000.0)
      .integer("max_queued_tasks", 8,
               "tasks waiting behind the running one; more are rejected (arm busy)", 1, 100000)
      .number("max_trajectory_s", 120.0, "longest Trajectory accepted (its last waypoint's t_s)",
              1.0, 3600.0)
      .integer("max_truth_fruitlets", 50000,
               "most fruitlets a BunchTruth may hold (memory: 1024 truths are kept)", 1, 184320);
}

ArmSettings arm_settings(const runtime::Config& c) {
  ArmSettings s;
  s.follower.control_period_s = 1.0 / c.number("control_rate_hz");
  s.follower.goal_tolerance_m = c.number("goal_tolerance_m");
  s.follower.settle_timeout_s = c.number("settle_timeout_s");
  s.follower.source_timeout_s = c.number("source_silence_s");
  s.follower.track_orientation = c.boolean("track_orientation");
  s.max_catch_up_steps = static_cast<int>(c.integer("max_catch_up_steps"));
  s.sim_clock_period_ms = c.number("sim_clock_period_ms");
  s.max_queued_tasks = static_cast<std::size_t>(c.integer("max_queued_tasks"));
  s.max_trajectory_s = c.number("max_trajectory_s");
  s.max_truth_fruitlets = static_cast<std::size_t>(c.integer("max_truth_fruitlets"));
  return s;
}

ArmLogic::ArmLogic(const ArmSettings& settings, std::string arm_id, std::int64_t started_wall_ns,
                   std::uint64_t ik_seed)
    : settings_(settings),
      arm_id_(std::move(arm_id)),
      started_wall_ns_(started_wall_ns),
      follower_(robot::Hp6Kinematics(), settings.follower, robot::JointVector::Zero()),
      reach_(hp6_reach()),
      ik_rng_(ik_seed) {
  last_tool_m_ = follower_.status().tool_pose.translation();
}

// ---- inputs -----------------------------------------------------------------------------------

ArmEvents ArmLogic::on_trajectory(const datethin_Trajectory& t, std::int64_t monotonic_ns) {
  ArmEvents events;
  const std::string_view addressed = dds::get_string(t.arm_id);
  if (!addressed.empty() && addressed != arm_id_) {
    events.counters.emplace_back("trajectory.other_arm");
    return events;
  }
  const TaskInfo info = task_info(t);
  const runtime::RevisionVerdict verdict = book_.verdict(t.task_id, t.revision);
  // Stale and duplicate revisions are ignored: the newer (or this same) one is the one the arm
  // runs.
  if (auto refusal = runtime::revision_refusal(runtime::Stage::arm, verdict, t.task_id, t.revision,
                                               book_.newest(t.task_id))) {
    events.rejections.emplace_back("Trajectory", std::move(*refusal));
    return events;
  }
  if (verdict == runtime::RevisionVerdict::cancelled) {
    publish_unrun(info, datethin_STATUS_CANCELLED, "cancelled before its trajectory arrived",
                  events);
    return events;
  }
  const bool is_new = verdict == runtime::RevisionVerdict::first;
  if (!admit(t, info, is_new, events)) return events;
  motion::Trajectory trajectory = to_motion(t);
  if (const auto restarted = planned_before_restart(t, trajectory)) {
    events.counters.emplace_back("trajectory.planned_before_restart");
    if (is_new) {
      quarantined_[t.task_id] = {info, monotonic_ns + kRestartQuarantineNs, restarted->reason()};
    }
    return events;
  }
  quarantined_.erase(t.task_id);
  submit(t, info, std::move(trajectory), is_new, events);
  return events;
}

bool ArmLogic::admit(const datethin_Trajectory& t, const TaskInfo& info, bool is_new,
                     ArmEvents& events) {
  if (const auto refusal = check_trajectory(t, settings_.max_trajectory_s, reach_)) {
    events.rejections.emplace_back(
        "Trajectory",
        refusal->with_reason("task " + std::to_string(t.task_id) + ": " + refusal->reason()));
    // A newer bad revision keeps the old plan.
    if (is_new) publish_unrun(info, datethin_STATUS_REJECTED, refusal->reason(), events);
    return false;
  }
  if (estopped_) {
    if (is_new) {
      publish_unrun(info, datethin_STATUS_CANCELLED, "emergency stop in force: " + latch_.why(),
                    events);
    }
    return false;
  }
  // Bounded backlog: a camera that finds bunches faster than the arm cuts them must not grow the
  // queue (and its memory) without end, nor leave tasks waiting past the producers' timeouts.
  if (is_new && follower_.status().queue_length >= settings_.max_queued_tasks) {
    publish_unrun(info, datethin_STATUS_REJECTED,
                  "arm busy: " + std::to_string(settings_.max_queued_tasks) +
                      " tasks already queued (max_queued_tasks)",
                  events);
    events.counters.emplace_back("rejected.queue_full");
    return false;
  }
  // The goal must have an IK solution at all (any branch) before the arm commits to the task.
  const runtime::Result<robot::IkSolution> ik = follower_.kinematics().solve_position(
      info.goal_m, follower_.status().joint_position_rad, {}, &ik_rng_);
  if (!ik) {
    refuse_unreachable(t, info, is_new, "goal unreachable: " + ik.refusal().reason(), events);
    return false;
  }
  return true;
}

void ArmLogic::refuse_unreachable(const datethin_Trajectory& t, const TaskInfo& info, bool is_new,
                                  const std::string& reason, ArmEvents& events) {
  if (is_new) {
    publish_unrun(info, datethin_STATUS_FAILED, reason, events);
  } else if (const auto r = follower_.cancel(t.task_id, reason)) {
    publish_result(*r, events, datethin_STATUS_FAILED);
  } else {
    publish_unrun(*book_.payload(t.task_id), datethin_STATUS_FAILED, reason, events);
  }
}

void ArmLogic::submit(const datethin_Trajectory& t, TaskInfo info, motion::Trajectory trajectory,
                      bool is_new, ArmEvents& events) {
  const std::size_t peak = motion::peak_speed_index(trajectory);
  info.planned_peak_speed_time_s = trajectory.waypoints[peak].time_s;
  // Thinning: the cut is at the waypoint closest to the goal (the cut point), the last of equally
  // close ones: the end of the planner's dwell, before its retreat (motion::cut_index).
  std::optional<double> cut_time_s;
  if (info.kind == datethin_TASK_THINNING)
    cut_time_s = trajectory.waypoints[motion::cut_index(trajectory)].time_s;
  if (!follower_.submit(robot::ArmTask{t.task_id, t.revision, std::move(trajectory), cut_time_s})) {
    events.rejections.emplace_back("Trajectory", arm_refusal(runtime::RefusalCode::invalid_input,
                                                             "task " + std::to_string(t.task_id) +
                                                                 " refused by the follower"));
    if (is_new)
      publish_unrun(info, datethin_STATUS_REJECTED, "refused by the arm follower", events);
    return;
  }
  track(book_, info);
  events.log.push_back(
      {LogLine::Level::info,
       fmt::format("\"task accepted\" task_id={} revision={} replanned={} waypoints={} queue={}",
                   t.task_id, t.revision, t.replanned, t.waypoints._length,
                   follower_.status().queue_length)});
}

std::optional<runtime::Refusal> ArmLogic::planned_before_restart(
    const datethin_Trajectory& t, const motion::Trajectory& m) const {
  if (t.header.wall_time_ns == 0 || t.header.wall_time_ns >= started_wall_ns_) return std::nullopt;
  // Not run even when it starts at the tool: it may have been done before the restart (the outcome
  // went with the old arm's writer), and a second cut of the same bunch is worse than a failure.
  const double off_m = (m.start_m - follower_.status().tool_pose.translation()).norm();
  return arm_refusal(
      runtime::RefusalCode::restarted,
      fmt::format(
          "arm restarted mid-task: trajectory planned before this arm started, from {:.3f} m away",
          off_m));
}

ArmEvents ArmLogic::on_trajectory_disposed(std::uint64_t task_id) {
  ArmEvents events;
  // Its outcome was published before the restart.
  if (quarantined_.erase(task_id) > 0)
    events.counters.emplace_back("trajectory.ended_before_restart");
  return events;
}

ArmEvents ArmLogic::on_cancel(const datethin_TaskCancel& c) {
  if (auto reserved = dds::reserved_id_refusal("TaskCancel", c.task_id, runtime::Stage::arm))
    return {.rejections = {std::move(*reserved)}};
  ArmEvents events;
  const std::string reason = "cancelled: " + std::string(dds::get_string(c.reason));
  if (book_.payload(c.task_id) == nullptr) {
    // Ended (or cancelled) already: a repeated cancel (`datethin-topic pub --count 3`) changes
    // nothing.
    if (const auto v = book_.verdict(c.task_id, 0);
        v == runtime::RevisionVerdict::ended || v == runtime::RevisionVerdict::cancelled) {
      events.counters.emplace_back("cancel.duplicate");
      return events;
    }
    (void)book_.cancel(c.task_id);  // remembered: cancelled when its trajectory comes
    events.counters.emplace_back("cancel.before_trajectory");
    return events;
  }
  if (const auto r = follower_.cancel(c.task_id, reason)) {
    publish_result(*r, events);
  } else {
    publish_unrun(*book_.payload(c.task_id), datethin_STATUS_CANCELLED, reason, events);
  }
  return events;
}

ArmEvents ArmLogic::on_safety(const datethin_SafetyStop& s) {
  ArmEvents events;
  if (const auto command = dds::enum_raw(s.command); command != datethin_SAFETY_HOLD &&
                                                     command != datethin_SAFETY_RESUME &&
                                                     command != datethin_SAFETY_EMERGENCY_STOP) {
    events.rejections.emplace_back(
        "SafetyStop", arm_refusal(runtime::RefusalCode::invalid_input,
                                  "unknown command " + std::to_string(dds::enum_raw(s.command))));
    return events;
  }
  const std::string source(dds::get_string(s.source));
  if (source.empty()) {
    // Refused like an unknown command: a RESUME clears only its own source's HOLD, so a command
    // must say whose it is.
    events.rejections.emplace_back("SafetyStop",
                                   arm_refusal(runtime::RefusalCode::invalid_input,
                                               "source is empty: a command must name who gave it"));
    return events;
  }
  if (s.command == datethin_SAFETY_RESUME && s.header.wall_time_ns != 0 &&
      s.header.wall_time_ns < latch_.wall_time_ns(source)) {
    // A late RESUME must not release a newer HOLD or emergency stop (a stale HOLD still holds).
    events.rejections.emplace_back(
        "SafetyStop",
        arm_refusal(runtime::RefusalCode::stale_sample,
                    "stale RESUME from " + source + ": sent before the command in force",
                    "safety.stale_resume"));
    return events;
  }
  const std::string reason(dds::get_string(s.reason));
  latch_.apply(source, s.command, reason, s.header.wall_time_ns);
  events.log.push_back(
      {LogLine::Level::warn,
       fmt::format("\"safety\" source={} command={} reason={}", runtime::quoted(source),
                   dds::enum_name(s.command), runtime::quoted(reason))});
  apply_safety(events);
  return events;
}

void ArmLogic::apply_safety(ArmEvents& events) {
  if (latch_.emergency() && !estopped_) {
    const std::string why = latch_.why();
    const std::vector<std::uint64_t> open = book_.open_ids();
    estopped_ = true;
    if (const auto r = follower_.emergency_stop(why))
      publish_result(*r, events, datethin_STATUS_CANCELLED);
    for (const std::uint64_t id : open) {
      if (const TaskInfo* info = book_.payload(id))
        publish_unrun(*info, datethin_STATUS_CANCELLED, "emergency stop: " + why, events);
    }
    events.errors.push_back("emergency stop: " + why);
  } else if (!latch_.emergency() && estopped_) {
    follower_.reset_emergency_stop();
    estopped_ = false;
    events.log.push_back({LogLine::Level::warn, "\"emergency stop cleared\""});
  }
  if (latch_.holding()) {
    follower_.hold();
  } else {
    follower_.resume();
  }
  events.service_state = service_state();
}

datethin_ServiceState ArmLogic::service_state() const {
  return estopped_ || silent_ ? datethin_SERVICE_DEGRADED : datethin_SERVICE_RUNNING;
}

ArmEvents ArmLogic::on_truth(const datethin_BunchTruth& truth) {
  ArmEvents events;
  if (const auto refusal = check_truth(truth, settings_.max_truth_fruitlets)) {
    events.rejections.emplace_back(
        "BunchTruth",
        refusal->with_reason("bunch " + std::to_string(truth.bunch_id) + ": " + refusal->reason()));
    return events;
  }
  if (const auto it = truths_.find(truth.bunch_id);
      it != truths_.end() && truth.header.source_time_ns <= it->second.source_time_ns) {
    // Ignored: the truth in hand is newer (or this same one, delivered again).
    const bool duplicate = truth.header.source_time_ns == it->second.source_time_ns;
    events.rejections.emplace_back(
        "BunchTruth", arm_refusal(duplicate ? runtime::RefusalCode::duplicate_sample
                                            : runtime::RefusalCode::stale_sample,
                                  std::string(duplicate ? "duplicate" : "stale") +
                                      " BunchTruth for bunch " + std::to_string(truth.bunch_id) +
                                      (duplicate ? ": the same source time as the one in hand"
                                                 : ": older than the one in hand"),
                                  duplicate ? "truth.duplicate" : "truth.stale"));
    return events;
  }
  if (truths_.insert_or_assign(truth.bunch_id, summarize(truth)).second)
    truth_order_.push_back(truth.bunch_id);
  events.counters.emplace_back("truth.accepted");
  while (truth_order_.size() > kTruthCapacity) {
    truths_.erase(truth_order_.front());
    truth_order_.pop_front();
  }
  return events;
}

// ---- control ----------------------------------------------------------------------------------

ArmEvents ArmLogic::end_quarantined(std::int64_t monotonic_ns) {
  ArmEvents events;
  for (auto it = quarantined_.begin(); it != quarantined_.end();) {
    if (it->second.fail_at_monotonic_ns > monotonic_ns) {
      ++it;
      continue;
    }
    const Quarantined q = std::move(it->second);
    it = quarantined_.erase(it);
    if (book_.verdict(q.info.task_id, q.info.revision) == runtime::RevisionVerdict::first)
      publish_unrun(q.info, datethin_STATUS_FAILED, q.reason, events);
  }
  return events;
}

ArmEvents ArmLogic::control_step(std::int64_t now_ns, bool source_matched) {
  ArmEvents events;
  const double now_s = static_cast<double>(now_ns) * 1e-9;
  if (settings_.follower.source_timeout_s > 0.0 && source_matched)
    follower_.note_source_alive(now_s);
  const std::optional<robot::TaskResult> result = follower_.step(now_s);
  const robot::ArmStatus status = follower_.status();
  track_release(result, status);
  if (result) publish_result(*result, events);
  const std::uint64_t active = status.active_task_id.value_or(0);
  if (active != tracked_task_) {
    tracked_task_ = active;
    tracked_time_s_ = control_period_s();  // the task's first period ran already
    release_.reset();
  }
  if (status.source_silent != silent_) {
    silent_ = status.source_silent;
    if (silent_) {
      events.errors.push_back("trajectory source silent for more than " +
                              std::to_string(settings_.follower.source_timeout_s) + " s: holding");
    } else {
      events.log.push_back({LogLine::Level::info, "\"trajectory source back\""});
    }
    events.service_state = service_state();
  }
  events.arm_state = arm_state(status);
  return events;
}

void ArmLogic::track_release(const std::optional<robot::TaskResult>& result,
                             const robot::ArmStatus& status) {
  const Eigen::Vector3d tool = status.tool_pose.translation();
  tool_velocity_mps_ = (tool - last_tool_m_) / control_period_s();
  last_tool_m_ = tool;
  // Throwing: the release is the moment of peak tool speed of the task's motion.
  const bool tracked_ran = (result && result->task_id == tracked_task_) ||
                           (status.active_task_id && *status.active_task_id == tracked_task_);
  if (tracked_ran) {
    tracked_time_s_ += control_period_s();
    release_.observe(tool, tool_velocity_mps_, tracked_time_s_);
  }
}

datethin_ArmState ArmLogic::arm_state(const robot::ArmStatus& status) const {
  datethin_ArmState s{};
  dds::set_string(s.arm_id, arm_id_);
  for (int j = 0; j < robot::kJointCount; ++j) {
    s.joint_position_rad[j] = status.joint_position_rad[j];
    s.joint_velocity_rad_s[j] = status.joint_velocity_radps[j];
  }
  s.tool_pose.position_m = dds::to_idl(status.tool_pose.translation());
  s.tool_pose.orientation = dds::to_idl(Eigen::Quaterniond(status.tool_pose.linear()));
  s.tool_velocity_m_s = dds::to_idl(tool_velocity_mps_);
  s.mode = to_idl(status.mode);
  s.active_task_id = status.active_task_id.value_or(0);
  if (status.active_task_id) {
    if (const TaskInfo* info = book_.payload(*status.active_task_id))
      s.active_revision = info->revision;
  }
  s.queue_length = static_cast<std::uint32_t>(status.queue_length);
  s.tracking_error_m = status.tracking_error_m;
  return s;
}

// ---- outcomes ---------------------------------------------------------------------------------

void ArmLogic::publish_result(const robot::TaskResult& r, ArmEvents& events,
                              std::optional<datethin_TaskStatus> status_override) {
  const TaskInfo* found = book_.payload(r.task_id);
  const TaskInfo info = found != nullptr ? *found : TaskInfo{r.task_id, r.revision};
  datethin_TaskOutcome o =
      outcome_of(info, r.revision, status_override.value_or(to_idl(r.status)), r.reason);
  o.duration_s = r.elapsed_s;
  o.movement_error_m = r.movement_error_m;
  o.tracking_error_max_m = r.max_tracking_error_m;
  o.goal_m = dds::to_idl(info.goal_m);
  o.cut_position_m = dds::to_idl(r.cut_tool_position_m);
  score(r, info, o);
  send_outcome(o, events);
}

void ArmLogic::score(const robot::TaskResult& r, const TaskInfo& info,
                     datethin_TaskOutcome& o) const {
  if (info.kind == datethin_TASK_THINNING && r.cut_reached) {
    // Scored only when the cut happened: a task that ended before its cut time cut nothing.
    const auto truth = truths_.find(info.bunch_id);
    if (info.bunch_id == 0 || truth == truths_.end()) return;
    const robot::CutScore score = robot::score_cut(r.cut_tool_position_m, info.goal_m,
                                                   cut_geometry(truth->second, info.goal_m));
    o.achieved_remaining_length_cm = score.achieved_length_m * 100.0;
    o.true_remaining_length_cm = truth->second.true_remaining_length_cm;
    o.fruits_left = score.fruitlets_left;
    o.fruits_target = truth->second.target_fruits_left;
  } else if (release_.released()) {
    o.release_position_m = dds::to_idl(release_.release().position_m);
    o.release_velocity_m_s = dds::to_idl(release_.release().velocity_mps);
    if (const auto landing = throw_landing(info, release_.release())) {
      o.landing_radius_m = landing->radius_m;
      o.landing_angle_deg = landing->angle_deg;
    }
  }
}

void ArmLogic::publish_unrun(const TaskInfo& info, datethin_TaskStatus status,
                             const std::string& reason, ArmEvents& events) {
  datethin_TaskOutcome o = outcome_of(info, info.revision, status, reason);
  o.goal_m = dds::to_idl(info.goal_m.allFinite() ? info.goal_m : Eigen::Vector3d::Zero());
  o.cut_position_m = dds::to_idl(last_tool_m_);
  send_outcome(o, events);
}

datethin_TaskOutcome ArmLogic::outcome_of(const TaskInfo& info, std::uint32_t revision,
                                          datethin_TaskStatus status,
                                          std::string_view reason) const {
  dds::OutcomeHead head = dds::head_of(info, status, datethin_STAGE_ARM, reason);
  head.revision = revision;  // the follower's result names the revision it ran
  datethin_TaskOutcome o = dds::task_outcome(head);
  dds::set_string(o.arm_id, arm_id_);
  o.planned_remaining_length_cm =
      std::isfinite(info.remaining_length_cm) ? info.remaining_length_cm : 0.0;
  o.fruits_left = -1;  // not scored
  o.fruits_target = -1;
  return o;
}

void ArmLogic::send_outcome(const datethin_TaskOutcome& o, ArmEvents& events) {
  book_.end(o.task_id);
  events.outcomes.push_back(o);
  events.counters.push_back(std::string("outcome.") + std::string(dds::enum_name(o.status)));
  events.log.push_back(
      {LogLine::Level::info,
       fmt::format("\"task ended\" task_id={} revision={} status={} movement_error_m={:.5f} "
                   "tracking_error_max_m={:.5f} duration_s={:.3f} reason={}",
                   o.task_id, o.revision, dds::enum_name(o.status), o.movement_error_m,
                   o.tracking_error_max_m, o.duration_s,
                   runtime::quoted(std::string(dds::get_string(o.reason))))});
}

}  // namespace datethin::armsim
