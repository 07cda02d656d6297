#include "arm_node.hpp"

#include "datethin/runtime/log.hpp"

#include <cmath>

namespace datethin::armsim {

namespace {
std::string arm_id_of(const dds::ServiceNode& node, const ArmOptions& options) {
  std::string id = options.arm_id.empty() ? node.instance() : options.arm_id;
  if (id.size() >= sizeof(datethin_ArmState{}.arm_id)) {
    throw runtime::ConfigError("--arm-id '" + id + "' is longer than 31 characters");
  }
  return id;
}
}  // namespace

ArmNode::ArmNode(dds::ServiceNode& node, const runtime::Config& config, const ArmOptions& options)
    : node_(node),
      settings_(arm_settings(config)),
      logic_(settings_, arm_id_of(node, options), runtime::wall_now_ns()),
      schedule_(static_cast<std::int64_t>(std::llround(settings_.follower.control_period_s * 1e9)),
                settings_.max_catch_up_steps),
      sim_clock_period_ns_(static_cast<std::int64_t>(settings_.sim_clock_period_ms * 1e6)),
      state_writer_(node.create_writer<datethin_ArmState>()),
      outcome_writer_(node.create_writer<datethin_TaskOutcome>()),
      trajectory_reader_(subscribe_trajectories()) {
  if (options.rate_factor) {
    // Start simulated time at the wall clock, so time stamps stay readable; it then runs faster.
    owned_.emplace(runtime::wall_now_ns(), runtime::monotonic_now_ns(), *options.rate_factor);
    clock_writer_ = &node.create_writer<datethin_SimClock>();
    node_.clock().on_sim_clock(owned_->sim_at(runtime::monotonic_now_ns()), owned_->rate_factor());
  }
  node_.subscribe<datethin_TaskCancel>([this](const auto& s) { apply(logic_.on_cancel(*s.data)); });
  node_.subscribe<datethin_SafetyStop>([this](const auto& s) { apply(logic_.on_safety(*s.data)); });
  node_.subscribe<datethin_BunchTruth>([this](const auto& s) { apply(logic_.on_truth(*s.data)); });
  // Wall period of one control step; at a rate factor above 1 the loop wakes that much sooner.
  const double rate = owned_ ? owned_->rate_factor() : 1.0;
  const double period_s = settings_.follower.control_period_s;
  node_.every(std::chrono::nanoseconds(static_cast<std::int64_t>(period_s * 1e9 / rate)),
              [this] { tick(); });
  node_.log().info("\"arm ready\" arm_id={} control_rate_hz={} owns_clock={} rate_factor={}",
                   runtime::quoted(logic_.arm_id()), 1.0 / period_s, owned_.has_value(), rate);
}

// Every sample, disposals too: a disposed Trajectory cancels its task (DESIGN, the task lifecycle).
const dds::Reader<datethin_Trajectory>& ArmNode::subscribe_trajectories() {
  return node_.subscribe_all<datethin_Trajectory>([this](const auto& s) {
    if (s.valid()) {
      apply(logic_.on_trajectory(*s.data, runtime::monotonic_now_ns()));
    } else if (s.info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED) {
      apply(logic_.on_trajectory_disposed(s.data->task_id));
    }
  });
}

void ArmNode::tick() {
  if (logic_.quarantined() > 0) apply(logic_.end_quarantined(runtime::monotonic_now_ns()));
  const std::int64_t monotonic_ns = owned_ ? runtime::monotonic_now_ns() : 0;
  const std::int64_t now_ns = run_due_steps(monotonic_ns);
  if (!owned_) return;
  node_.clock().on_sim_clock(now_ns, owned_->rate_factor());
  if (monotonic_ns - last_sim_clock_wall_ns_ >= sim_clock_period_ns_) {
    datethin_SimClock c{};
    c.sim_time_ns = now_ns;
    c.rate_factor = owned_->rate_factor();
    (void)node_.publish(*clock_writer_, c);
    last_sim_clock_wall_ns_ = monotonic_ns;
  }
}

std::int64_t ArmNode::run_due_steps(std::int64_t monotonic_ns) {
  std::int64_t now_ns = owned_ ? owned_->sim_at(monotonic_ns) : node_.clock().now_ns();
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
    apply(logic_.control_step(schedule_.next_ns(), trajectory_reader_.matched() > 0));
    schedule_.advance();
  }
  return now_ns;
}

void ArmNode::apply(const ArmEvents& events) {
  for (const dds::InputRefusal& r : events.rejections) node_.reject(r.input, r.refusal);
  for (const datethin_TaskOutcome& o : events.outcomes) {
    datethin_TaskOutcome out = o;
    (void)node_.publish(outcome_writer_, out);
  }
  for (const std::string& counter : events.counters) node_.add_to_counter(counter);
  for (const LogLine& line : events.log) runtime::write(node_.log(), line);
  for (const std::string& error : events.errors) node_.error(error);
  if (events.service_state) node_.set_state(*events.service_state);
  if (events.arm_state) {
    datethin_ArmState state = *events.arm_state;
    (void)node_.publish(state_writer_, state);
  }
}

}  // namespace datethin::armsim
