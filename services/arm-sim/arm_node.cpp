#include "arm_node.hpp"

#include "datethin/dds/checks.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/log.hpp"
#include "datethin/runtime/validate.hpp"

#include <Eigen/Geometry>

#include <fmt/format.h>
#include <cmath>
#include <limits>

namespace datethin::armsim {

namespace {
constexpr std::size_t kTruthCapacity = 1024;
constexpr double kMinFruitletRadiusM = 1e-4;
constexpr double kMaxFruitletRadiusM = 0.1;  // a date fruitlet is about a centimetre
// The HP6's reach about its shoulder (docs/robot.md): 0.15 + 0.57 + |(0.155, 0.635)| + 0.095 m. The
// planner plans inside a smaller, configurable shell; this one only refuses what no HP6 reaches.
motion::Workspace hp6_reach() {
  motion::Workspace w;
  w.min_radius_m = 0.0;
  w.max_radius_m = 1.47;
  w.min_height_m = -std::numeric_limits<double>::max();
  w.max_height_m = std::numeric_limits<double>::max();
  return w;
}
// How long a plan from before a restart waits for the planner's dispose before it ends FAILED.
constexpr auto kRestartQuarantineNs =
    static_cast<std::int64_t>(runtime::limits::kRestartQuarantineS * 1e9);
static_assert(runtime::limits::kRestartQuarantineS > runtime::limits::kMaxDisposeGraceS,
              "a plan from before a restart must outwait the planner's dispose");

Eigen::Vector3d vec(const datethin_Vector3& v) {
  return {v.x, v.y, v.z};
}
datethin_Vector3 to_idl(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

robot::FollowerConfig follower_config(const runtime::Config& c) {
  robot::FollowerConfig f;
  f.control_period_s = 1.0 / c.number("control_rate_hz");
  f.goal_tolerance_m = c.number("goal_tolerance_m");
  f.settle_timeout_s = c.number("settle_timeout_s");
  f.source_timeout_s = c.number("source_silence_s");
  f.track_orientation = c.boolean("track_orientation");
  return f;
}

// Why a Trajectory cannot be run at all (empty when it can): ids, enums, numbers, timing, the
// tool orientations, a service limit on its duration, and the goal and every waypoint within the
// arm's reach.
std::string check_trajectory(const datethin_Trajectory& t, double max_duration_s,
                             const motion::Workspace& reach) {
  if (runtime::is_reserved_task_id(t.task_id)) return std::string(runtime::kReservedTaskIdReason);
  // Raw values first: an out-of-range enum from the wire must not be loaded as the enum type.
  if (const auto kind = dds::enum_raw(t.kind);
      kind != datethin_TASK_THINNING && kind != datethin_TASK_THROWING) {
    return "unknown task kind " + std::to_string(kind);
  }
  runtime::Validator v;
  if (!dds::known_enum(v, "flight_model", t.flight_model, "a FlightModel").ok())
    return v.rejection()->reason;
  if (const auto field = dds::find_non_finite(t)) return "non-finite value in " + *field;
  if (!v.positive("dt_s", t.dt_s).ok()) return v.rejection()->reason;
  const auto waypoints = dds::view(t.waypoints);
  if (waypoints.empty()) return "no waypoints";
  if (waypoints.front().t_s < 0.0) return "first waypoint before t = 0";
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    if (!(waypoints[i].t_s > waypoints[i - 1].t_s)) {
      return "waypoint times not increasing at index " + std::to_string(i);
    }
  }
  if (waypoints.back().t_s > max_duration_s) {
    return fmt::format("the motion lasts {:.1f} s, longer than max_trajectory_s {:.1f} s",
                       waypoints.back().t_s, max_duration_s);
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const auto& q = waypoints[i].tool_orientation;
    if (!v.unit_quaternion("waypoints[" + std::to_string(i) + "].tool_orientation", q.w, q.x, q.y,
                           q.z)
             .ok()) {
      return v.rejection()->reason;
    }
  }
  if (const std::string why = reach.check(vec(t.goal_m)); !why.empty())
    return "goal outside the workspace: " + why;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (const std::string why = reach.check(vec(waypoints[i].position_m)); !why.empty()) {
      return "waypoint " + std::to_string(i) + ": " + why;
    }
  }
  return {};
}

// Why a BunchTruth cannot be scored against (empty when it can).
std::string check_truth(const datethin_BunchTruth& t, std::size_t max_fruitlets) {
  runtime::Validator v;
  v.check(t.bunch_id != 0, "bunch_id 0 is reserved (0: bunch unknown)");
  dds::known_enum(v, "whorl", t.whorl, "a Whorl");
  dds::known_enum(v, "epoch", t.epoch, "an Epoch");
  if (!v.ok()) return v.rejection()->reason;
  if (const auto field = dds::find_non_finite(t)) return "non-finite value in " + *field;
  const auto& b = t.bundling_point_m;
  const auto& q = t.bunch_pose.orientation;
  v.in_range("remaining_length_cm", t.remaining_length_cm, 0.0,
             runtime::limits::kMaxRemainingLengthCm)
      .distance_at_most("bundling_point_m", b.x, b.y, b.z, runtime::limits::kMaxDistanceFromBaseM)
      .unit_quaternion("bunch_pose.orientation", q.w, q.x, q.y, q.z)
      .in_range("sway.amplitude_deg", t.sway.amplitude_deg, 0.0, 90.0);
  if (t.sway.amplitude_deg > 0.0) v.positive("sway.period_s", t.sway.period_s);
  std::size_t fruitlets = 0;
  const auto spikelets = dds::view(t.spikelets);
  for (std::size_t i = 0; i < spikelets.size() && v.ok(); ++i) {
    const std::string at = "spikelets[" + std::to_string(i) + "]";
    v.check(spikelets[i].cluster <= 2,
            at + ".cluster " + std::to_string(spikelets[i].cluster) + " is not 0, 1 or 2");
    const auto fs = dds::view(spikelets[i].fruitlets);
    for (std::size_t k = 0; k < fs.size() && v.ok(); ++k) {
      v.in_range(at + ".fruitlets[" + std::to_string(k) + "].radius_m", fs[k].radius_m,
                 kMinFruitletRadiusM, kMaxFruitletRadiusM);
    }
    fruitlets += fs.size();
  }
  if (!v.ok()) return v.rejection()->reason;
  if (fruitlets > max_fruitlets) {
    return std::to_string(fruitlets) + " fruitlets, at most " + std::to_string(max_fruitlets) +
           " (max_truth_fruitlets)";
  }
  return {};
}

motion::Trajectory to_motion(const datethin_Trajectory& t) {
  motion::Trajectory m;
  m.dt_s = t.dt_s;
  m.tau_s = t.dmp.tau_s;
  m.goal_m = vec(t.goal_m);
  const auto waypoints = dds::view(t.waypoints);
  m.waypoints.reserve(waypoints.size());
  for (const datethin_Waypoint& w : waypoints) {
    motion::Waypoint o;
    o.time_s = w.t_s;
    o.position_m = vec(w.position_m);
    o.velocity_mps = vec(w.velocity_m_s);
    o.acceleration_mps2 = vec(w.acceleration_m_s2);
    Eigen::Quaterniond q(w.tool_orientation.w, w.tool_orientation.x, w.tool_orientation.y,
                         w.tool_orientation.z);
    o.tool_orientation = q.norm() > 1e-9 ? q.normalized() : Eigen::Quaterniond::Identity();
    m.waypoints.push_back(o);
  }
  m.start_m = m.waypoints.front().position_m;
  return m;
}

datethin_ArmMode to_idl(robot::ArmMode mode) {
  switch (mode) {
    case robot::ArmMode::idle:
      return datethin_ARM_IDLE;
    case robot::ArmMode::running:
      return datethin_ARM_MOVING;
    case robot::ArmMode::holding:
      return datethin_ARM_HOLDING;
    case robot::ArmMode::emergency_stopped:
      return datethin_ARM_EMERGENCY_STOPPED;
  }
  return datethin_ARM_FAULT;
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

ArmNode::ArmNode(dds::ServiceNode& node, const runtime::Config& config, const ArmOptions& options)
    : node_(node),
      arm_id_(options.arm_id.empty() ? node.instance() : options.arm_id),
      started_wall_ns_(runtime::wall_now_ns()),
      control_period_s_(1.0 / config.number("control_rate_hz")),
      source_silence_s_(config.number("source_silence_s")),
      follower_(robot::Hp6Kinematics(), follower_config(config), robot::JointVector::Zero()),
      schedule_(static_cast<std::int64_t>(std::llround(control_period_s_ * 1e9)),
                static_cast<int>(config.integer("max_catch_up_steps"))),
      sim_clock_period_ns_(static_cast<std::int64_t>(config.number("sim_clock_period_ms") * 1e6)),
      max_trajectory_s_(config.number("max_trajectory_s")),
      max_queued_tasks_(static_cast<std::size_t>(config.integer("max_queued_tasks"))),
      max_truth_fruitlets_(static_cast<std::size_t>(config.integer("max_truth_fruitlets"))),
      reach_(hp6_reach()),
      trajectory_reader_(node.participant()),
      cancel_reader_(node.participant()),
      safety_reader_(node.participant()),
      truth_reader_(node.participant()),
      state_writer_(node.participant()),
      outcome_writer_(node.participant()) {
  if (arm_id_.size() >= sizeof(datethin_ArmState{}.arm_id)) {
    throw runtime::ConfigError("--arm-id '" + arm_id_ + "' is longer than 31 characters");
  }
  if (options.rate_factor) {
    // Start simulated time at the wall clock, so time stamps stay readable; it then runs faster.
    owned_.emplace(runtime::wall_now_ns(), runtime::monotonic_now_ns(), *options.rate_factor);
    clock_writer_.emplace(node.participant());
    node_.clock().on_sim_clock(owned_->sim_at(runtime::monotonic_now_ns()), owned_->rate_factor());
  }
  last_tool_m_ = follower_.status().tool_pose.translation();
  node_.subscribe_all<datethin_Trajectory>(trajectory_reader_, [this](const auto& s) {
    if (s.valid()) {
      on_trajectory(*s.data);
    } else if (s.info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED &&
               quarantined_.erase(s.data->task_id) > 0) {
      node_.add_to_counter(
          "trajectory.ended_before_restart");  // its outcome was published before the restart
    }
  });
  node_.subscribe<datethin_TaskCancel>(cancel_reader_,
                                       [this](const auto& s) { on_cancel(*s.data); });
  node_.subscribe<datethin_SafetyStop>(safety_reader_,
                                       [this](const auto& s) { on_safety(*s.data); });
  node_.subscribe<datethin_BunchTruth>(truth_reader_, [this](const auto& s) { on_truth(*s.data); });
  // Wall period of one control step; at a rate factor above 1 the loop wakes that much sooner.
  const double rate = owned_ ? owned_->rate_factor() : 1.0;
  node_.every(std::chrono::nanoseconds(static_cast<std::int64_t>(control_period_s_ * 1e9 / rate)),
              [this] { tick(); });
  node_.log().info("\"arm ready\" arm_id={} control_rate_hz={} owns_clock={} rate_factor={}",
                   runtime::quoted(arm_id_), 1.0 / control_period_s_, owned_.has_value(), rate);
}

// ---- inputs -----------------------------------------------------------------------------------

void ArmNode::on_trajectory(const datethin_Trajectory& t) {
  const std::string_view addressed = dds::get_string(t.arm_id);
  if (!addressed.empty() && addressed != arm_id_) {
    node_.add_to_counter("trajectory.other_arm");
    return;
  }
  TaskInfo info;
  info.task_id = t.task_id;
  info.revision = t.revision;
  // Unknown enums from the wire are not loaded as the enum type (check_trajectory refuses them).
  info.kind = dds::enum_in_range(t.kind) ? t.kind : datethin_TASK_THINNING;
  info.bunch_id = t.bunch_id;
  info.goal_m = vec(t.goal_m);
  info.remaining_length_cm = t.remaining_length_cm;
  info.flight_model =
      dds::enum_in_range(t.flight_model) ? t.flight_model : datethin_FLIGHT_BALLISTIC;
  info.throw_angle_deg = t.throw_angle_deg;
  info.throw_radius_m = t.throw_radius_m;
  info.capture_time_ns = t.capture_time_ns;

  const runtime::RevisionVerdict verdict = book_.verdict(t.task_id, t.revision);
  // Stale and duplicate revisions are ignored: the newer (or this same) one is the one the arm
  // runs.
  if (const auto refused =
          runtime::revision_rejection(verdict, t.task_id, t.revision, book_.newest(t.task_id))) {
    node_.reject("Trajectory", *refused);
    return;
  }
  if (verdict == runtime::RevisionVerdict::cancelled) {
    publish_unrun(info, datethin_STATUS_CANCELLED, "cancelled before its trajectory arrived");
    return;
  }
  const bool is_new = verdict == runtime::RevisionVerdict::first;
  if (const std::string why = check_trajectory(t, max_trajectory_s_, reach_); !why.empty()) {
    node_.reject("Trajectory", "task " + std::to_string(t.task_id) + ": " + why);
    if (is_new)
      publish_unrun(info, datethin_STATUS_REJECTED,
                    why);  // a newer bad revision keeps the old plan
    return;
  }
  if (estopped_) {
    if (is_new)
      publish_unrun(info, datethin_STATUS_CANCELLED, "emergency stop in force: " + latch_.why());
    return;
  }
  // Bounded backlog: a camera that finds bunches faster than the arm cuts them must not grow the
  // queue (and its memory) without end, nor leave tasks waiting past the producers' timeouts.
  if (is_new && follower_.status().queue_length >= max_queued_tasks_) {
    publish_unrun(info, datethin_STATUS_REJECTED,
                  "arm busy: " + std::to_string(max_queued_tasks_) +
                      " tasks already queued (max_queued_tasks)");
    node_.add_to_counter("rejected.queue_full");
    return;
  }
  // The goal must have an IK solution at all (any branch) before the arm commits to the task.
  const robot::IkResult ik = follower_.kinematics().solve_position(
      info.goal_m, follower_.status().joint_position_rad, {}, &ik_rng_);
  if (!ik.success) {
    const std::string why = "goal unreachable: " + ik.reason;
    if (is_new) {
      publish_unrun(info, datethin_STATUS_FAILED, why);
    } else if (const auto r = follower_.cancel(t.task_id, why)) {
      publish_result(*r, datethin_STATUS_FAILED);
    } else {
      publish_unrun(*book_.payload(t.task_id), datethin_STATUS_FAILED, why);
    }
    return;
  }
  motion::Trajectory trajectory = to_motion(t);
  if (const std::string why = planned_before_restart(t, trajectory); !why.empty()) {
    node_.add_to_counter("trajectory.planned_before_restart");
    if (is_new)
      quarantined_[t.task_id] = {info, runtime::monotonic_now_ns() + kRestartQuarantineNs, why};
    return;
  }
  quarantined_.erase(t.task_id);
  const std::size_t peak = motion::peak_speed_index(trajectory);
  info.planned_peak_speed_time_s = trajectory.waypoints[peak].time_s;
  // Thinning: the cut is at the waypoint closest to the goal (the cut point), the last of equally
  // close ones: the end of the planner's dwell, before its retreat (motion::cut_index).
  std::optional<double> cut_time_s;
  if (info.kind == datethin_TASK_THINNING)
    cut_time_s = trajectory.waypoints[motion::cut_index(trajectory)].time_s;
  if (!follower_.submit(robot::ArmTask{t.task_id, t.revision, std::move(trajectory), cut_time_s})) {
    node_.reject("Trajectory", "task " + std::to_string(t.task_id) + " refused by the follower");
    if (is_new) publish_unrun(info, datethin_STATUS_REJECTED, "refused by the arm follower");
    return;
  }
  track(book_, info);
  node_.log().info("\"task accepted\" task_id={} revision={} replanned={} waypoints={} queue={}",
                   t.task_id, t.revision, t.replanned, t.waypoints._length,
                   follower_.status().queue_length);
}

std::string ArmNode::planned_before_restart(const datethin_Trajectory& t,
                                            const motion::Trajectory& m) const {
  if (t.header.wall_time_ns == 0 || t.header.wall_time_ns >= started_wall_ns_) return {};
  // Not run even when it starts at the tool: it may have been done before the restart (the outcome
  // went with the old arm's writer), and a second cut of the same bunch is worse than a failure.
  const double off_m = (m.start_m - follower_.status().tool_pose.translation()).norm();
  return fmt::format(
      "arm restarted mid-task: trajectory planned before this arm started, from {:.3f} m away",
      off_m);
}

void ArmNode::on_cancel(const datethin_TaskCancel& c) {
  if (runtime::is_reserved_task_id(c.task_id)) {
    node_.reject("TaskCancel", std::string(runtime::kReservedTaskIdReason));
    return;
  }
  const std::string reason = "cancelled: " + std::string(dds::get_string(c.reason));
  if (book_.payload(c.task_id) == nullptr) {
    // Ended (or cancelled) already: a repeated cancel (`datethin-topic pub --count 3`) changes
    // nothing.
    if (const auto v = book_.verdict(c.task_id, 0);
        v == runtime::RevisionVerdict::ended || v == runtime::RevisionVerdict::cancelled) {
      node_.add_to_counter("cancel.duplicate");
      return;
    }
    (void)book_.cancel(c.task_id);  // remembered: cancelled when its trajectory comes
    node_.add_to_counter("cancel.before_trajectory");
    return;
  }
  if (const auto r = follower_.cancel(c.task_id, reason)) {
    publish_result(*r);
  } else {
    publish_unrun(*book_.payload(c.task_id), datethin_STATUS_CANCELLED, reason);
  }
}

void ArmNode::on_safety(const datethin_SafetyStop& s) {
  if (const auto command = dds::enum_raw(s.command); command != datethin_SAFETY_HOLD &&
                                                     command != datethin_SAFETY_RESUME &&
                                                     command != datethin_SAFETY_EMERGENCY_STOP) {
    node_.reject("SafetyStop", "unknown command " + std::to_string(dds::enum_raw(s.command)));
    return;
  }
  const std::string source(dds::get_string(s.source));
  if (source.empty()) {
    // Refused like an unknown command: a RESUME clears only its own source's HOLD, so a command
    // must say whose it is.
    node_.reject("SafetyStop", "source is empty: a command must name who gave it");
    return;
  }
  if (s.command == datethin_SAFETY_RESUME && s.header.wall_time_ns != 0 &&
      s.header.wall_time_ns < latch_.wall_time_ns(source)) {
    // A late RESUME must not release a newer HOLD or emergency stop (a stale HOLD still holds).
    node_.reject("SafetyStop",
                 "stale RESUME from " + source + ": sent before the command in force");
    node_.add_to_counter("safety.stale_resume");
    return;
  }
  latch_.apply(source, s.command, std::string(dds::get_string(s.reason)), s.header.wall_time_ns);
  node_.log().warn("\"safety\" source={} command={} reason={}",
                   runtime::quoted(std::string(dds::get_string(s.source))),
                   dds::enum_name(s.command),
                   runtime::quoted(std::string(dds::get_string(s.reason))));
  apply_safety();
}

void ArmNode::apply_safety() {
  if (latch_.emergency() && !estopped_) {
    const std::string why = latch_.why();
    const std::vector<std::uint64_t> open = book_.open_ids();
    estopped_ = true;
    if (const auto r = follower_.emergency_stop(why)) publish_result(*r, datethin_STATUS_CANCELLED);
    for (const std::uint64_t id : open) {
      if (const TaskInfo* info = book_.payload(id))
        publish_unrun(*info, datethin_STATUS_CANCELLED, "emergency stop: " + why);
    }
    node_.error("emergency stop: " + why);
  } else if (!latch_.emergency() && estopped_) {
    follower_.reset_emergency_stop();
    estopped_ = false;
    node_.log().warn("\"emergency stop cleared\"");
  }
  if (latch_.holding()) {
    follower_.hold();
  } else {
    follower_.resume();
  }
  node_.set_state(estopped_ || silent_ ? datethin_SERVICE_DEGRADED : datethin_SERVICE_RUNNING);
}

void ArmNode::on_truth(const datethin_BunchTruth& truth) {
  if (const std::string why = check_truth(truth, max_truth_fruitlets_); !why.empty()) {
    node_.reject("BunchTruth", "bunch " + std::to_string(truth.bunch_id) + ": " + why);
    return;
  }
  if (const auto it = truths_.find(truth.bunch_id);
      it != truths_.end() && truth.header.source_time_ns <= it->second.source_time_ns) {
    // Ignored: the truth in hand is newer (or this same one, delivered again).
    const bool duplicate = truth.header.source_time_ns == it->second.source_time_ns;
    node_.reject("BunchTruth", std::string(duplicate ? "duplicate" : "stale") +
                                   " BunchTruth for bunch " + std::to_string(truth.bunch_id) +
                                   (duplicate ? ": the same source time as the one in hand"
                                              : ": older than the one in hand"));
    node_.add_to_counter(duplicate ? "truth.duplicate" : "truth.stale");
    return;
  }
  if (truths_.insert_or_assign(truth.bunch_id, summarize(truth)).second)
    truth_order_.push_back(truth.bunch_id);
  node_.add_to_counter("truth.accepted");
  while (truth_order_.size() > kTruthCapacity) {
    truths_.erase(truth_order_.front());
    truth_order_.pop_front();
  }
}

// ---- control loop -----------------------------------------------------------------------------

void ArmNode::end_quarantined() {
  const std::int64_t now_ns = runtime::monotonic_now_ns();
  for (auto it = quarantined_.begin(); it != quarantined_.end();) {
    if (it->second.fail_at_monotonic_ns > now_ns) {
      ++it;
      continue;
    }
    const Quarantined q = std::move(it->second);
    it = quarantined_.erase(it);
    if (book_.verdict(q.info.task_id, q.info.revision) == runtime::RevisionVerdict::first) {
      publish_unrun(q.info, datethin_STATUS_FAILED, q.reason);
    }
  }
}

void ArmNode::tick() {
  if (!quarantined_.empty()) end_quarantined();
  std::int64_t now_ns = 0;
  std::int64_t monotonic_ns = 0;
  if (owned_) {
    monotonic_ns = runtime::monotonic_now_ns();
    now_ns = owned_->sim_at(monotonic_ns);
  } else {
    now_ns = node_.clock().now_ns();
  }
  const int steps = schedule_.due(now_ns);
  if (schedule_.last_skipped() > 0) {
    if (owned_) {
      // Owning the clock, fall behind by slowing simulated time rather than skipping motion.
      owned_->slip(static_cast<std::int64_t>(schedule_.last_skipped()) * schedule_.period_ns());
      now_ns = owned_->sim_at(monotonic_ns);
    }
    node_.set_counter("control.skipped_steps", schedule_.skipped());
  }
  for (int i = 0; i < steps; ++i) {
    // Owning the clock, a step happens at its own time: what it publishes is stamped with it,
    // not with the end of a catch-up burst.
    if (owned_) node_.clock().on_sim_clock(schedule_.next_ns(), owned_->rate_factor());
    control_step(schedule_.next_ns());
    schedule_.advance();
  }
  if (owned_) node_.clock().on_sim_clock(now_ns, owned_->rate_factor());
  if (owned_ && monotonic_ns - last_sim_clock_wall_ns_ >= sim_clock_period_ns_) {
    datethin_SimClock c{};
    c.sim_time_ns = now_ns;
    c.rate_factor = owned_->rate_factor();
    (void)node_.publish(*clock_writer_, c);
    last_sim_clock_wall_ns_ = monotonic_ns;
  }
}

void ArmNode::control_step(std::int64_t now_ns) {
  const double now_s = static_cast<double>(now_ns) * 1e-9;
  if (source_silence_s_ > 0.0 && trajectory_reader_.matched() > 0)
    follower_.note_source_alive(now_s);
  const std::optional<robot::TaskResult> result = follower_.step(now_s);
  const robot::ArmStatus status = follower_.status();
  const Eigen::Vector3d tool = status.tool_pose.translation();
  tool_velocity_mps_ = (tool - last_tool_m_) / control_period_s_;
  last_tool_m_ = tool;
  // Throwing: the release is the moment of peak tool speed of the task's motion.
  const bool tracked_ran = (result && result->task_id == tracked_task_) ||
                           (status.active_task_id && *status.active_task_id == tracked_task_);
  if (tracked_ran) {
    tracked_time_s_ += control_period_s_;
    release_.observe(tool, tool_velocity_mps_, tracked_time_s_);
  }
  if (result) publish_result(*result);
  const std::uint64_t active = status.active_task_id.value_or(0);
  if (active != tracked_task_) {
    tracked_task_ = active;
    tracked_time_s_ = control_period_s_;  // the task's first period ran already
    release_.reset();
  }
  if (status.source_silent != silent_) {
    silent_ = status.source_silent;
    if (silent_) {
      node_.error("trajectory source silent for more than " + std::to_string(source_silence_s_) +
                  " s: holding");
    } else {
      node_.log().info("\"trajectory source back\"");
    }
    node_.set_state(estopped_ || silent_ ? datethin_SERVICE_DEGRADED : datethin_SERVICE_RUNNING);
  }
  publish_arm_state(status);
}

void ArmNode::publish_arm_state(const robot::ArmStatus& status) {
  datethin_ArmState s{};
  dds::set_string(s.arm_id, arm_id_);
  for (int j = 0; j < robot::kJointCount; ++j) {
    s.joint_position_rad[j] = status.joint_position_rad[j];
    s.joint_velocity_rad_s[j] = status.joint_velocity_radps[j];
  }
  s.tool_pose.position_m = to_idl(status.tool_pose.translation());
  const Eigen::Quaterniond q(status.tool_pose.linear());
  s.tool_pose.orientation = {q.w(), q.x(), q.y(), q.z()};
  s.tool_velocity_m_s = to_idl(tool_velocity_mps_);
  s.mode = to_idl(status.mode);
  s.active_task_id = status.active_task_id.value_or(0);
  if (status.active_task_id) {
    if (const TaskInfo* info = book_.payload(*status.active_task_id))
      s.active_revision = info->revision;
  }
  s.queue_length = static_cast<std::uint32_t>(status.queue_length);
  s.tracking_error_m = status.tracking_error_m;
  (void)node_.publish(state_writer_, s);
}

// ---- outcomes ---------------------------------------------------------------------------------

void ArmNode::publish_result(const robot::TaskResult& r,
                             std::optional<datethin_TaskStatus> status_override) {
  const TaskInfo* found = book_.payload(r.task_id);
  TaskInfo info = found != nullptr ? *found : TaskInfo{r.task_id, r.revision};
  datethin_TaskOutcome o{};
  switch (r.status) {
    case robot::TaskStatus::done:
      o.status = datethin_STATUS_DONE;
      break;
    case robot::TaskStatus::failed:
      o.status = datethin_STATUS_FAILED;
      break;
    case robot::TaskStatus::cancelled:
      o.status = datethin_STATUS_CANCELLED;
      break;
  }
  if (status_override) o.status = *status_override;
  o.revision = r.revision;
  dds::set_string(o.reason, r.reason);
  o.duration_s = r.elapsed_s;
  o.movement_error_m = r.movement_error_m;
  o.tracking_error_max_m = r.max_tracking_error_m;
  o.goal_m = to_idl(info.goal_m);
  o.cut_position_m = to_idl(r.cut_tool_position_m);
  o.fruits_left = -1;  // not scored
  o.fruits_target = -1;
  if (info.kind == datethin_TASK_THINNING && r.cut_reached) {
    // Scored only when the cut happened: a task that ended before its cut time cut nothing.
    const auto truth = truths_.find(info.bunch_id);
    if (info.bunch_id != 0 && truth != truths_.end()) {
      const robot::CutScore score = robot::score_cut(r.cut_tool_position_m, info.goal_m,
                                                     cut_geometry(truth->second, info.goal_m));
      o.achieved_remaining_length_cm = score.achieved_length_m * 100.0;
      o.true_remaining_length_cm = truth->second.true_remaining_length_cm;
      o.fruits_left = score.fruitlets_left;
      o.fruits_target = truth->second.target_fruits_left;
    }
  } else if (release_.released()) {
    o.release_position_m = to_idl(release_.release().position_m);
    o.release_velocity_m_s = to_idl(release_.release().velocity_mps);
    if (const auto landing = throw_landing(info, release_.release())) {
      o.landing_radius_m = landing->radius_m;
      o.landing_angle_deg = landing->angle_deg;
    }
  }
  send_outcome(o, info);
}

void ArmNode::publish_unrun(const TaskInfo& info, datethin_TaskStatus status,
                            const std::string& reason) {
  datethin_TaskOutcome o{};
  o.status = status;
  o.revision = info.revision;
  dds::set_string(o.reason, reason);
  o.goal_m = to_idl(info.goal_m.allFinite() ? info.goal_m : Eigen::Vector3d::Zero());
  o.cut_position_m = to_idl(last_tool_m_);
  o.fruits_left = -1;
  o.fruits_target = -1;
  const TaskInfo copy = info;  // `info` may live in the book, which send_outcome changes
  send_outcome(o, copy);
}

void ArmNode::send_outcome(datethin_TaskOutcome& o, const TaskInfo& info) {
  o.task_id = info.task_id;
  o.kind = info.kind;
  o.stage = datethin_STAGE_ARM;
  o.bunch_id = info.bunch_id;
  dds::set_string(o.arm_id, arm_id_);
  o.planned_remaining_length_cm =
      std::isfinite(info.remaining_length_cm) ? info.remaining_length_cm : 0.0;
  o.capture_time_ns = info.capture_time_ns;
  const std::uint64_t task_id = info.task_id;
  book_.end(task_id);
  (void)node_.publish(outcome_writer_, o);
  node_.add_to_counter(std::string("outcome.") + std::string(dds::enum_name(o.status)));
  node_.log().info(
      "\"task ended\" task_id={} revision={} status={} movement_error_m={:.5f} "
      "tracking_error_max_m={:.5f} "
      "duration_s={:.3f} reason={}",
      task_id, o.revision, dds::enum_name(o.status), o.movement_error_m, o.tracking_error_max_m,
      o.duration_s, runtime::quoted(std::string(dds::get_string(o.reason))));
}

}  // namespace datethin::armsim
