#pragma once
// The service runtime's DDS half: one participant per process, the loop that dispatches samples
// and timers on one thread, the ServiceStatus writer (refreshed at 1 Hz and on every state
// change), the SimClock follower, header stamping, and counting of everything received,
// published, rejected and dropped (including DDS's own sample-lost and sample-rejected), and the
// loss of an input's last live writer (liveliness) or of its deadline (see watch_writers).
//
// Handlers run on the loop thread, so a service's state needs no locks. A handler that throws
// has its sample counted as rejected with the exception's text; the service goes on.

#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/fields.hpp"
#include "datethin/dds/sequence_gaps.hpp"
#include "datethin/dds/waitset.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/runtime/config.hpp"
#include "datethin/runtime/options.hpp"
#include "datethin/runtime/refusal.hpp"
#include "datethin/runtime/task_book.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

namespace datethin::dds {

// Points Cyclone DDS at `dds_config_path` if given, else keeps $CYCLONEDDS_URI if set, else
// uses the project's loopback config (compiled in from deploy/cyclonedds-loopback.xml).
// Returns a description of what is in force, for the log.
std::string apply_dds_config(const std::string& dds_config_path);
// The compiled-in loopback config (XML text).
std::string_view loopback_dds_config();

class ServiceNode {
 public:
  struct Settings {
    runtime::RuntimeOptions options;
    bool owns_clock = false;  // publishes SimClock instead of following it
    std::chrono::milliseconds status_period{1000};
  };

  explicit ServiceNode(Settings settings);
  ~ServiceNode();
  ServiceNode(const ServiceNode&) = delete;
  ServiceNode& operator=(const ServiceNode&) = delete;

  [[nodiscard]] const Participant& participant() const { return participant_; }
  [[nodiscard]] runtime::Clock& clock() { return clock_; }
  [[nodiscard]] spdlog::logger& log() const { return *log_; }
  [[nodiscard]] const std::string& service() const { return settings_.options.service; }
  [[nodiscard]] const std::string& instance() const { return settings_.options.instance; }
  [[nodiscard]] const runtime::Partition& partition() const { return settings_.options.partition; }
  // Whether this instance handles `task_id` (always, unless started with --partition K/N, N > 1).
  // A task of another partition is counted as "other_partition" here when it is not.
  [[nodiscard]] bool owns(std::uint64_t task_id);

  // A reader of T on this participant that calls `on_sample` on the loop thread for every valid
  // sample. The node owns its readers and writers: they live exactly as long as the node, so a
  // service's callbacks and the retirements pending at stop never meet a destroyed entity,
  // whatever the order of the service's members. The reference stays valid as long as the node.
  template <TopicType T>
  const Reader<T>& subscribe(std::function<void(const Received<T>&)> on_sample);
  // Also hands over instance-state notifications (disposed, no writers).
  template <TopicType T>
  const Reader<T>& subscribe_all(std::function<void(const Received<T>&)> on_sample);
  // A writer of T on this participant, owned by the node (see subscribe).
  template <TopicType T>
  const Writer<T>& create_writer();
  // Low-level: calls `on_data` on the loop thread when `reader` has samples (it must take them),
  // and `poll_losses` once a second to report DDS's own losses. For type-erased readers.
  void watch(dds_entity_t reader, std::function<void()> on_data, std::function<void()> poll_losses);
  // Runs `fn` on the loop thread every `period` of wall time.
  void every(std::chrono::nanoseconds period, std::function<void()> fn);

  // Stamps the header (producer, instance, per-writer sequence number, source and wall time),
  // writes, and counts. Returns false (counted as dropped, logged) when the write fails.
  // The instance is then retired as the writer's policy says (WriterPolicy: a TaskOutcome's is
  // unregistered QosLimits::kOutcomeRetention later).
  template <TopicType T>
  bool publish(const Writer<T>& writer, T& sample);

  enum class Retire { unregister, dispose_and_unregister };
  // Ends task `task_id`'s instance (keyed by TaskKey<T>) in `writer` after `grace` (monotonic
  // time): disposes it first when asked (readers learn the task is over), then unregisters it,
  // which frees the instance in the writer's history and, once they have taken its last sample, in
  // every reader. Without it the readers' max_instances (QosLimits::kTaskMaxInstances) fill after
  // that many tasks and every later task is refused. Not at once: with keep-last 1 a dispose
  // replaces the sample in the writer's history, and a reader still waiting for a retransmission (a
  // loaded recorder) would lose it. Counted as retired.<Topic>; a second call for a pending one is
  // ignored; run() carries out the pending ones when the service stops.
  template <TopicType T>
  void retire(const Writer<T>& writer, std::uint64_t task_id, std::chrono::nanoseconds grace,
              Retire how);
  // Retirements scheduled and not yet carried out (tests, status).
  [[nodiscard]] std::size_t retirements_pending() const { return retirements_.size(); }

  // Counts a refused input and records the reason in the log and in ServiceStatus.
  void reject(std::string_view input, const std::string& reason);
  // The same, also counted under refusal.counter() when it names one (stale_revisions).
  void reject(std::string_view input, const runtime::Refusal& refusal);
  void drop(std::string_view what, std::uint64_t count, const std::string& reason);
  void error(const std::string& message);  // last_error without a rejection
  void add_to_counter(const std::string& name, std::uint64_t delta = 1);
  void set_counter(const std::string& name, std::uint64_t value);
  void set_state(datethin_ServiceState state);

  // Loops until SIGINT/SIGTERM or stop(). Publishes a final SERVICE_STOPPING status.
  int run();
  void stop();
  [[nodiscard]] bool stopping() const;

  struct Counters {
    std::uint64_t received = 0, published = 0, rejected = 0, dropped = 0;
  };
  [[nodiscard]] Counters counters() const { return counters_; }

 private:
  // Whether an input still has a live writer: once one was seen, losing the last one (a peer
  // stopped or was killed: its lease ran out) is said in the log, last_error and the counters
  // peers_lost.<Topic> / peers_back.<Topic>; a missed requested deadline in
  // deadline_missed.<Topic>.
  struct WriterWatch {
    std::string topic;
    bool seen_writer = false;
    bool live = false;
    std::uint32_t deadline_missed_total = 0;
    bool deadline_missing = false;  // missed at the last poll
  };
  struct Subscription {
    std::unique_ptr<ReadCondition> condition;
    std::function<void()> drain;
    std::function<void()> poll_losses;
    dds_entity_t reader = 0;
    WriterWatch writers;
  };
  struct Retirement {
    dds_entity_t writer;
    std::uint64_t task_id;
    std::function<void()> carry_out;
  };
  struct Timer {
    std::chrono::nanoseconds period;
    std::chrono::steady_clock::time_point due;
    std::function<void()> fn;
  };

  void publish_status();
  void retire_due(std::int64_t monotonic_ns);
  void watch_writers(Subscription& sub);
  void stamp(datethin_Header& header, dds_entity_t writer);
  template <class E>
  const E& own(std::shared_ptr<E> endpoint) {
    endpoints_.push_back(endpoint);
    return *endpoint;
  }
  template <TopicType T>
  void subscribe_impl(const Reader<T>& reader, std::function<void(const Received<T>&)> on_sample,
                      bool all);
  template <TopicType T>
  void drain(const Reader<T>& reader, const std::function<void(const Received<T>&)>& on_sample,
             bool all);

  Settings settings_;
  std::shared_ptr<spdlog::logger> log_;
  runtime::Clock clock_;
  Participant participant_;
  WaitSet waitset_;
  GuardCondition stop_guard_;
  int shutdown_id_ = 0;
  Writer<datethin_ServiceStatus> status_writer_;
  // The services' readers and writers; before subscriptions_, whose read conditions go first.
  std::vector<std::shared_ptr<const void>> endpoints_;
  std::vector<Subscription> subscriptions_;
  std::vector<Timer> timers_;
  std::multimap<std::int64_t, Retirement> retirements_;  // by monotonic due time, ns
  std::set<std::pair<dds_entity_t, std::uint64_t>> retiring_;
  std::map<dds_entity_t, std::uint64_t> sequence_numbers_;
  std::map<std::string, std::uint64_t> extra_counters_;
  Counters counters_;
  datethin_ServiceState state_ = datethin_SERVICE_STARTING;
  std::string last_error_;
  std::int64_t last_error_time_ns_ = 0;
  std::int64_t started_monotonic_ns_;
};

// ---- template members ----------------------------------------------------------------------

template <TopicType T>
const Reader<T>& ServiceNode::subscribe(std::function<void(const Received<T>&)> on_sample) {
  const Reader<T>& reader = own(std::make_shared<Reader<T>>(participant_));
  subscribe_impl(reader, std::move(on_sample), false);
  return reader;
}

template <TopicType T>
const Reader<T>& ServiceNode::subscribe_all(std::function<void(const Received<T>&)> on_sample) {
  const Reader<T>& reader = own(std::make_shared<Reader<T>>(participant_));
  subscribe_impl(reader, std::move(on_sample), true);
  return reader;
}

template <TopicType T>
const Writer<T>& ServiceNode::create_writer() {
  return own(std::make_shared<Writer<T>>(participant_));
}

template <TopicType T>
void ServiceNode::subscribe_impl(const Reader<T>& reader,
                                 std::function<void(const Received<T>&)> on_sample, bool all) {
  // Sensor samples are each wanted (every frame is a bunch to thin), so the ones that never arrive
  // are counted from the writers' sequence numbers (Cyclone raises no SAMPLE_LOST for a sample a
  // full keep-last history overwrote). Task topics keep the newest revision by design: a gap
  // there is a superseded revision, not a loss.
  std::shared_ptr<SequenceGaps> gaps;
  if constexpr (TopicTraits<T>::profile == QosProfile::sensor)
    gaps = std::make_shared<SequenceGaps>();
  watch(
      reader.handle(),
      [this, &reader, on_sample, all, gaps] {
        drain<T>(
            reader,
            [&](const Received<T>& s) {
              if (gaps && s.valid())
                gaps->on_sample(s.info.publication_handle, s.data->header.sequence_number);
              on_sample(s);
            },
            all);
      },
      [this, &reader, gaps] {
        if (const auto lost = reader.take_lost_count()) {
          drop(TopicTraits<T>::name, lost, "DDS reported samples lost");
        }
        if (const auto rejected = reader.take_rejected_count()) {
          drop(TopicTraits<T>::name, rejected, "DDS rejected samples (resource limits)");
        }
        if (const auto missed = gaps ? gaps->take_new_missing() : 0) {
          drop(TopicTraits<T>::name, missed,
               "never received (gaps in the writer's sequence numbers: overwritten in a full "
               "history)");
        }
      });
}

template <TopicType T>
void ServiceNode::drain(const Reader<T>& reader,
                        const std::function<void(const Received<T>&)>& on_sample, bool all) {
  for (;;) {
    auto samples = reader.take(16);
    if (samples.empty()) return;
    for (const auto& s : samples) {
      if (!s.valid() && !all) continue;
      if (s.valid()) ++counters_.received;
      try {
        on_sample(s);
      } catch (const std::exception& e) {
        reject(TopicTraits<T>::name, e.what());
      }
    }
  }
}

template <TopicType T>
bool ServiceNode::publish(const Writer<T>& writer, T& sample) {
  stamp(sample.header, writer.handle());
  try {
    writer.write(sample);
  } catch (const Error& e) {
    drop(TopicTraits<T>::name, 1, e.what());
    return false;
  }
  ++counters_.published;
  if constexpr (requires { TaskKey<T>::field; }) {
    if (const auto& after = writer.policy().unregister_after_publish)
      retire(writer, sample.*TaskKey<T>::field, *after, Retire::unregister);
  }
  return true;
}

template <TopicType T>
void ServiceNode::retire(const Writer<T>& writer, std::uint64_t task_id,
                         std::chrono::nanoseconds grace, Retire how) {
  if (!retiring_.emplace(writer.handle(), task_id).second) return;
  const std::int64_t due_ns =
      runtime::monotonic_now_ns() + static_cast<std::int64_t>(grace.count());
  retirements_.emplace(
      due_ns, Retirement{writer.handle(), task_id, [this, &writer, task_id, how] {
                           T key{};
                           key.*TaskKey<T>::field = task_id;
                           try {
                             if (how == Retire::dispose_and_unregister) writer.dispose(key);
                             writer.unregister(key);
                             ++extra_counters_[std::string("retired.") + TopicTraits<T>::name];
                           } catch (const Error& e) {
                             error(std::string("retiring ") + TopicTraits<T>::name + " " +
                                   std::to_string(task_id) + ": " + e.what());
                           }
                         }});
}

}  // namespace datethin::dds
