#include "recorder.hpp"

#include "datethin/dds/contract.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/sequence_gaps.hpp"
#include "datethin/idl_text.hpp"
#include "datethin/recording/mcap_recording.hpp"
#include "datethin/recording/recording.hpp"
#include "datethin/runtime/log.hpp"

#include <algorithm>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

namespace datethin::recorder {

std::vector<std::string> select_topics(const std::vector<std::string>& topics,
                                       const std::vector<std::string>& exclude) {
  for (const auto& list : {topics, exclude}) {
    for (const auto& name : list) {
      if (!dds::find_topic_type(name)) throw std::invalid_argument("unknown topic '" + name + "'");
    }
  }
  std::vector<std::string> out;
  for (const auto& t : dds::topic_types()) {
    const std::string name(t.name);
    if (!topics.empty() && std::find(topics.begin(), topics.end(), name) == topics.end()) continue;
    if (std::find(exclude.begin(), exclude.end(), name) != exclude.end()) continue;
    out.push_back(name);
  }
  return out;
}

namespace {

// Where `record` writes: the SQLite recording or an MCAP file, with the same calls.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual void add_topic(const std::string& name, const std::string& type_name,
                         const std::string& qos) = 0;
  virtual void append(const std::vector<recording::Sample>& batch) = 0;
  virtual void set_stats(const std::string& topic, const recording::TopicStats& stats) = 0;
  virtual void set_meta(const std::string& key, const std::string& value) = 0;
  virtual void close() = 0;
};

template <class File>
class FileSink final : public Sink {
 public:
  template <class... Args>
  explicit FileSink(Args&&... args) : file_(std::forward<Args>(args)...) {}
  void add_topic(const std::string& name, const std::string& type_name,
                 const std::string& qos) override {
    file_.add_topic(name, type_name, qos);
  }
  void append(const std::vector<recording::Sample>& batch) override { file_.append(batch); }
  void set_stats(const std::string& topic, const recording::TopicStats& stats) override {
    file_.set_stats(topic, stats);
  }
  void set_meta(const std::string& key, const std::string& value) override {
    file_.set_meta(key, value);
  }
  void close() override {
    if constexpr (requires(File f) { f.close(); }) file_.close();
  }

 private:
  File file_;
};

std::unique_ptr<Sink> open_sink(const std::string& path, const RecordOptions& o) {
  if (o.format == "mcap") {
    return std::make_unique<FileSink<recording::McapWriter>>(path, std::string(kIdlText),
                                                             compression_named(o.compression));
  }
  return std::make_unique<FileSink<recording::Writer>>(path);
}

// Batches samples off the receive thread into one transaction per period. The queue is bounded
// in bytes: when the disk falls behind (a hundred 640x480 frames a second is about 90 MB/s) a
// sample beyond the bound is refused and counted, never held in memory without limit. Samples of
// the other topics (tasks, commands, status) still pass up to twice the bound: they are what a
// recording of a run must have, and they are small next to the frames that fill the queue.
class BatchWriter {
 public:
  BatchWriter(Sink& file, std::chrono::nanoseconds period, std::size_t max_queued_bytes)
      : file_(file), period_(period), max_queued_bytes_(max_queued_bytes) {
    thread_ = std::thread([this] { loop(); });
  }
  ~BatchWriter() { finish(); }
  BatchWriter(const BatchWriter&) = delete;
  BatchWriter& operator=(const BatchWriter&) = delete;

  // False when the queue is full: the sample is dropped (counted by the caller).
  [[nodiscard]] bool push(recording::Sample s, bool sensor) {
    std::lock_guard lock(mutex_);
    const std::size_t bytes = s.bytes.size();
    const std::size_t bound = sensor ? max_queued_bytes_ : 2 * max_queued_bytes_;
    if (queued_bytes_ + bytes > bound) return false;
    queued_bytes_ += bytes;
    queue_.push_back(std::move(s));
    return true;
  }
  void finish() {
    {
      std::lock_guard lock(mutex_);
      if (done_) return;
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  std::map<std::string, std::uint64_t> written() const {
    std::lock_guard lock(mutex_);
    return written_;
  }
  std::string error() const {
    std::lock_guard lock(mutex_);
    return error_;
  }

 private:
  void loop() {
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait_for(lock, period_, [this] { return done_; });
      std::vector<recording::Sample> batch;
      batch.swap(queue_);
      queued_bytes_ = 0;
      const bool last = done_;
      lock.unlock();
      try {
        file_.append(batch);
        lock.lock();
        for (const auto& s : batch) ++written_[s.topic];
      } catch (const std::exception& e) {
        lock.lock();
        error_ = e.what();
      }
      if (last && queue_.empty()) return;
    }
  }

  Sink& file_;
  std::chrono::nanoseconds period_;
  std::size_t max_queued_bytes_;
  std::size_t queued_bytes_ = 0;  // of the samples in queue_
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<recording::Sample> queue_;
  std::map<std::string, std::uint64_t> written_;
  std::string error_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace

namespace {
bool every_sample_counts(dds::QosProfile profile) {
  switch (profile) {
    case dds::QosProfile::sensor:
    case dds::QosProfile::task:
    case dds::QosProfile::command:
    case dds::QosProfile::safety:
      return true;
    case dds::QosProfile::arm_state:
    case dds::QosProfile::status:
    case dds::QosProfile::clock:
      return false;
  }
  return false;
}

// Never overwrite a recording (a recorder restarted by the launcher must not wipe the last one):
// run.db exists -> run.1.db, run.2.db, ...
std::string fresh_path(const std::string& wanted) {
  if (!std::filesystem::exists(wanted)) return wanted;
  const std::filesystem::path p(wanted);
  for (int n = 1;; ++n) {
    auto candidate =
        p.parent_path() / (p.stem().string() + "." + std::to_string(n) + p.extension().string());
    if (!std::filesystem::exists(candidate)) return candidate.string();
  }
}
}  // namespace

namespace {

// One reader per recorded topic, with the topic's statistics.
struct RecordedTopics {
  std::vector<std::unique_ptr<dds::RawReader>> readers;
  std::map<std::string, recording::TopicStats> stats;
  // Samples that never reached the recorder, from the writers' sequence numbers (Cyclone reports
  // no loss when a keep-last history overwrites an untaken sample). Only for the topics whose
  // every sample counts; ArmState, SimClock (best effort, high rate) and ServiceStatus (the newest
  // state is what matters) skip samples by design.
  std::map<std::string, dds::SequenceGaps> gaps;
  std::map<std::string, std::uint64_t> queue_full;  // refused since the last report, per topic
};

void open_topics(dds::ServiceNode& node, Sink& file, const std::vector<std::string>& names,
                 RecordedTopics& topics) {
  for (const auto& name : names) {
    const auto* type = dds::find_topic_type(name);
    file.add_topic(name, type->descriptor->m_typename, std::string(dds::to_string(type->profile)));
    file.set_meta(std::string(dds::kContractMetaPrefix) + name, dds::contract_text(*type));
    topics.readers.push_back(std::make_unique<dds::RawReader>(node.participant(), *type));
    topics.stats[name] = {};
    if (every_sample_counts(type->profile)) topics.gaps[name] = {};
  }
}

recording::Sample to_recorded(const std::string& topic, const dds::RawSample& s) {
  recording::Sample out;
  out.topic = topic;
  out.source_time_ns = s.header.source_time_ns;
  out.receive_time_ns = runtime::wall_now_ns();
  out.writer = std::string(dds::get_string(s.header.producer)) + "/" +
               std::string(dds::get_string(s.header.instance)) + "#" +
               std::to_string(s.info.publication_handle);
  out.sequence_number = s.header.sequence_number;
  return out;
}

// On data: queue every sample for the batch writer. On status: count what DDS lost or refused.
void watch_topics(dds::ServiceNode& node, BatchWriter& batches, RecordedTopics& topics) {
  auto& stats = topics.stats;
  auto& queue_full = topics.queue_full;
  for (const auto& reader : topics.readers) {
    const std::string name(reader->topic().type().name);
    auto* r = reader.get();
    dds::SequenceGaps* topic_gaps = topics.gaps.count(name) ? &topics.gaps.at(name) : nullptr;
    const bool sensor = reader->topic().type().profile == dds::QosProfile::sensor;
    node.watch(
        r->handle(),
        [&stats, &queue_full, &batches, r, name, topic_gaps, sensor] {
          for (;;) {
            auto samples = r->take(32);
            if (samples.empty()) return;
            for (auto& s : samples) {
              recording::Sample out = to_recorded(name, s);
              if (topic_gaps)
                topic_gaps->on_sample(s.info.publication_handle, s.header.sequence_number);
              out.bytes = std::move(s.bytes);
              ++stats[name].received;
              if (!batches.push(std::move(out), sensor)) ++queue_full[name];
            }
          }
        },
        [&stats, &node, r, name, topic_gaps] {
          const auto lost = r->take_lost_count();
          const auto rejected = r->take_rejected_count();
          stats[name].dds_lost += lost;
          stats[name].dds_rejected += rejected;
          if (lost + rejected)
            node.drop(name, lost + rejected, "DDS reported samples lost or rejected");
          if (const auto missed = topic_gaps ? topic_gaps->take_new_missing() : 0) {
            node.drop(name, missed,
                      "never reached the recorder (gaps in the writer's sequence numbers)");
          }
        });
  }
}

// Once a second: refused samples as drops, and the received and written counters.
void report_every_second(dds::ServiceNode& node, BatchWriter& batches, RecordedTopics& topics) {
  node.every(std::chrono::seconds(1), [&node, &batches, &topics] {
    for (auto& [name, refused] : topics.queue_full) {
      if (refused == 0) continue;
      node.drop(name, refused, "recorder queue full (the disk is behind; max_queued_mib)");
      node.add_to_counter("queue_full." + name, refused);
      refused = 0;
    }
    const auto written = batches.written();
    for (const auto& [name, st] : topics.stats) {
      if (st.received == 0) continue;
      node.set_counter("received." + name, st.received);
      node.set_counter("written." + name, written.count(name) ? written.at(name) : 0);
    }
    if (const auto e = batches.error(); !e.empty()) node.error(e);
  });
}

// The final statistics per topic, into the file and the log.
void close_topics(dds::ServiceNode& node, Sink& file, const BatchWriter& batches,
                  RecordedTopics& topics) {
  const auto written = batches.written();
  for (auto& [name, st] : topics.stats) {
    st.written = written.count(name) ? written.at(name) : 0;
    st.dropped = st.received - std::min(st.received, st.written);
    if (topics.gaps.count(name))
      st.dds_lost += topics.gaps.at(name).missing();  // exact now: late arrivals are in
    file.set_stats(name, st);
    if (st.received || st.dds_lost) {
      node.log().info(
          "\"topic\" name={} received={} written={} dropped={} dds_lost={} dds_rejected={}", name,
          st.received, st.written, st.dropped, st.dds_lost, st.dds_rejected);
    }
  }
}

}  // namespace

int record(dds::ServiceNode& node, const RecordOptions& o) {
  const auto names = select_topics(o.topics, o.exclude);
  const std::string path = fresh_path(o.out);
  if (path != o.out)
    node.log().warn("\"output exists, not overwritten\" wanted={} out={}", runtime::quoted(o.out),
                    runtime::quoted(path));
  const std::unique_ptr<Sink> sink = open_sink(path, o);
  Sink& file = *sink;
  file.set_meta("recorder_instance", node.instance());
  file.set_meta("started_wall_ns", std::to_string(runtime::wall_now_ns()));
  RecordedTopics topics;
  open_topics(node, file, names, topics);
  BatchWriter batches(file,
                      std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::duration<double>(o.batch_period_s)),
                      static_cast<std::size_t>(o.max_queued_mib * 1024.0 * 1024.0));
  watch_topics(node, batches, topics);
  report_every_second(node, batches, topics);
  if (o.duration_s > 0) {
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(o.duration_s);
    node.every(std::chrono::milliseconds(50), [&node, until] {
      if (std::chrono::steady_clock::now() >= until) node.stop();
    });
  }
  node.log().info("\"recording\" out={} topics={}", runtime::quoted(path), names.size());
  const int code = node.run();
  batches.finish();
  close_topics(node, file, batches, topics);
  file.set_meta("stopped_wall_ns", std::to_string(runtime::wall_now_ns()));
  file.close();
  return batches.error().empty() ? code : runtime::kExitFailure;
}

}  // namespace datethin::recorder
