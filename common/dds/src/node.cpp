#include "datethin/dds/node.hpp"

#include "datethin/runtime/log.hpp"
#include "dds_config_default.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <limits>

namespace datethin::dds {

std::string_view loopback_dds_config() {
  return kLoopbackDdsConfig;
}

std::string apply_dds_config(const std::string& dds_config_path) {
  if (!dds_config_path.empty()) {
    const std::string uri = "file://" + std::filesystem::absolute(dds_config_path).string();
    ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    return uri;
  }
  if (const char* env = std::getenv("CYCLONEDDS_URI"); env != nullptr && *env != '\0') {
    return std::string("$CYCLONEDDS_URI=") + env;
  }
  ::setenv("CYCLONEDDS_URI", std::string(kLoopbackDdsConfig).c_str(), 1);
  return "built-in loopback config (deploy/cyclonedds-loopback.xml)";
}

namespace {
runtime::RuntimeOptions with_defaults(runtime::RuntimeOptions o) {
  if (o.instance.empty()) o.instance = o.service;
  return o;
}
std::shared_ptr<spdlog::logger> logger_for(const runtime::RuntimeOptions& o) {
  if (auto existing = spdlog::get(o.service + "/" + o.instance)) return existing;
  auto log = spdlog::default_logger();
  return log ? log : runtime::init_logging(o.service, o.instance, o.log_level);
}
}  // namespace

ServiceNode::ServiceNode(Settings settings)
    : settings_((settings.options = with_defaults(settings.options), std::move(settings))),
      log_(logger_for(settings_.options)),
      participant_(static_cast<dds_domainid_t>(settings_.options.domain_id)),
      waitset_(participant_.handle()),
      stop_guard_(participant_.handle()),
      status_writer_(participant_),
      started_monotonic_ns_(runtime::monotonic_now_ns()) {
  waitset_.attach(stop_guard_.handle(), 0);
  shutdown_id_ = Shutdown::add_guard(stop_guard_.handle());
  if (!settings_.owns_clock) {
    subscribe<datethin_SimClock>([this](const Received<datethin_SimClock>& s) {
      clock_.on_sim_clock(s.data->sim_time_ns, s.data->rate_factor);
    });
  }
  publish_status();
}

ServiceNode::~ServiceNode() {
  Shutdown::remove_guard(shutdown_id_);
}

void ServiceNode::watch(dds_entity_t reader, std::function<void()> drain_fn,
                        std::function<void()> poll_losses) {
  Subscription sub{std::make_unique<ReadCondition>(reader),
                   std::move(drain_fn),
                   std::move(poll_losses),
                   reader,
                   {}};
  std::array<char, 128> name{};
  if (dds_get_name(dds_get_topic(reader), name.data(), name.size()) > 0)
    sub.writers.topic = name.data();
  const auto token = static_cast<dds_attach_t>(subscriptions_.size() + 1);
  waitset_.attach(sub.condition->handle(), token);
  subscriptions_.push_back(std::move(sub));
}

void ServiceNode::every(std::chrono::nanoseconds period, std::function<void()> fn) {
  timers_.push_back(Timer{period, std::chrono::steady_clock::now() + period, std::move(fn)});
}

void ServiceNode::stamp(datethin_Header& header, dds_entity_t writer) {
  set_string(header.producer, service());
  set_string(header.instance, instance());
  header.sequence_number = ++sequence_numbers_[writer];
  header.source_time_ns = clock_.now_ns();
  header.wall_time_ns = runtime::wall_now_ns();
}

void ServiceNode::reject(std::string_view input, const std::string& reason) {
  ++counters_.rejected;
  last_error_ = std::string("rejected ") + std::string(input) + ": " + reason;
  last_error_time_ns_ = runtime::wall_now_ns();
  log_->warn("\"rejected input\" input={} reason={}", input, runtime::quoted(reason));
}

void ServiceNode::reject(std::string_view input, const runtime::Refusal& refusal) {
  reject(input, refusal.reason());
  if (!refusal.counter().empty()) add_to_counter(refusal.counter());
}

void ServiceNode::drop(std::string_view what, std::uint64_t count, const std::string& reason) {
  counters_.dropped += count;
  extra_counters_[std::string("dropped.") + std::string(what)] += count;
  last_error_ =
      std::string("dropped ") + std::to_string(count) + " " + std::string(what) + ": " + reason;
  last_error_time_ns_ = runtime::wall_now_ns();
  log_->warn("\"dropped samples\" topic={} count={} reason={}", what, count,
             runtime::quoted(reason));
}

void ServiceNode::error(const std::string& message) {
  last_error_ = message;
  last_error_time_ns_ = runtime::wall_now_ns();
  log_->error("{}", runtime::quoted(message));
}

void ServiceNode::add_to_counter(const std::string& name, std::uint64_t delta) {
  extra_counters_[name] += delta;
}

bool ServiceNode::owns(std::uint64_t task_id) {
  if (settings_.options.partition.owns(task_id)) return true;
  ++extra_counters_["other_partition"];
  return false;
}

void ServiceNode::set_counter(const std::string& name, std::uint64_t value) {
  extra_counters_[name] = value;
}

void ServiceNode::set_state(datethin_ServiceState state) {
  if (state == state_) return;
  state_ = state;
  log_->info("\"state\" state={}", enum_name(state));
  publish_status();
}

void ServiceNode::publish_status() {
  datethin_ServiceStatus s{};
  set_string(s.service, service());
  set_string(s.instance, instance());
  s.state = state_;
  s.received = counters_.received;
  s.published = counters_.published;
  s.rejected = counters_.rejected;
  s.dropped = counters_.dropped;
  set_string(s.last_error, last_error_);
  s.last_error_time_ns = last_error_time_ns_;
  s.uptime_s = static_cast<double>(runtime::monotonic_now_ns() - started_monotonic_ns_) * 1e-9;
  std::vector<datethin_Counter> extra;
  extra.reserve(std::min<std::size_t>(extra_counters_.size(), datethin_MAX_STATUS_COUNTERS));
  for (const auto& [name, value] : extra_counters_) {
    if (extra.size() == datethin_MAX_STATUS_COUNTERS) break;
    datethin_Counter c{};
    set_string(c.name, name);
    c.value = value;
    extra.push_back(c);
  }
  borrow(s.counters, extra.data(), extra.size());
  stamp(s.header, status_writer_.handle());
  try {
    status_writer_.write(s);
  } catch (const Error& e) {
    log_->warn("\"status not published\" reason={}", runtime::quoted(e.what()));
  }
}

void ServiceNode::retire_due(std::int64_t monotonic_ns) {
  while (!retirements_.empty() && retirements_.begin()->first <= monotonic_ns) {
    auto node = retirements_.extract(retirements_.begin());
    retiring_.erase({node.mapped().writer, node.mapped().task_id});
    node.mapped().carry_out();
  }
}

void ServiceNode::watch_writers(Subscription& sub) {
  WriterWatch& w = sub.writers;
  dds_liveliness_changed_status_t live{};
  if (dds_get_liveliness_changed_status(sub.reader, &live) == DDS_RETCODE_OK) {
    const bool now_live = live.alive_count > 0;
    if (now_live && !w.live && w.seen_writer) {
      ++extra_counters_["peers_back." + w.topic];
      log_->info("\"writer back\" topic={} live_writers={}", w.topic, live.alive_count);
    } else if (!now_live && w.live) {
      ++extra_counters_["peers_lost." + w.topic];
      last_error_ = "no live writer of " + w.topic + " (writer lost)";
      last_error_time_ns_ = runtime::wall_now_ns();
      log_->warn(
          "\"writer lost\" topic={} reason=\"no live writer (stopped, or its lease expired)\"",
          w.topic);
    }
    w.seen_writer = w.seen_writer || now_live;
    w.live = now_live;
  }
  dds_requested_deadline_missed_status_t missed{};
  if (dds_get_requested_deadline_missed_status(sub.reader, &missed) == DDS_RETCODE_OK &&
      missed.total_count > w.deadline_missed_total) {
    extra_counters_["deadline_missed." + w.topic] += missed.total_count - w.deadline_missed_total;
    w.deadline_missed_total = missed.total_count;
    // Said once per silence, and only while a writer is live: a lost writer has said so above.
    if (w.live && !w.deadline_missing) {
      last_error_ = w.topic + " deadline missed: a writer went silent";
      last_error_time_ns_ = runtime::wall_now_ns();
      log_->warn("\"deadline missed\" topic={} total={}", w.topic, missed.total_count);
    }
    w.deadline_missing = true;
  } else {
    w.deadline_missing = false;
  }
}

bool ServiceNode::stopping() const {
  return Shutdown::requested() || stop_guard_.triggered();
}

void ServiceNode::stop() {
  stop_guard_.trigger();
}

int ServiceNode::run() {
  if (state_ == datethin_SERVICE_STARTING) set_state(datethin_SERVICE_RUNNING);
  auto next_status = std::chrono::steady_clock::now() + settings_.status_period;
  while (!stopping()) {
    auto now = std::chrono::steady_clock::now();
    auto wake = next_status;
    for (const auto& t : timers_) wake = std::min(wake, t.due);
    if (!retirements_.empty()) {
      const auto until_due =
          std::chrono::nanoseconds(retirements_.begin()->first - runtime::monotonic_now_ns());
      wake = std::min(wake, now + std::max(until_due, std::chrono::nanoseconds::zero()));
    }
    const auto triggered = waitset_.wait(std::max(std::chrono::nanoseconds::zero(), wake - now));
    for (const auto token : triggered) {
      if (token == 0) continue;
      subscriptions_.at(static_cast<std::size_t>(token - 1)).drain();
    }
    now = std::chrono::steady_clock::now();
    for (auto& t : timers_) {
      if (now >= t.due && !stopping()) {
        try {
          t.fn();
        } catch (const std::exception& e) {
          error(std::string("timer failed: ") + e.what());
        }
        t.due = std::max(t.due + t.period, now);
      }
    }
    retire_due(runtime::monotonic_now_ns());
    if (now >= next_status) {
      for (auto& sub : subscriptions_) {
        sub.poll_losses();
        watch_writers(sub);
      }
      publish_status();
      next_status = now + settings_.status_period;
    }
  }
  // The tasks are over either way: a clean stop carries out the pending retirements now (readers
  // learn of the disposals; deleting the writers would only unregister).
  retire_due(std::numeric_limits<std::int64_t>::max());
  state_ = datethin_SERVICE_STOPPING;
  publish_status();
  log_->info("\"stopped\" signal={} received={} published={} rejected={} dropped={}",
             Shutdown::signal_received(), counters_.received, counters_.published,
             counters_.rejected, counters_.dropped);
  return runtime::kExitOk;
}

}  // namespace datethin::dds
