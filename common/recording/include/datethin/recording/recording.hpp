#pragma once
// A recording file. SQLite with a rollback journal and 64 KiB pages, one transaction per batch: a
// process killed at any moment leaves a file that opens without a repair step, losing at most the
// batch in flight.
//
// Tables: meta(key, value); topics(id, name, type_name, qos); samples(id, topic_id,
// source_time_ns, receive_time_ns, writer, sequence_number, data); topic_stats(topic_id,
// received, written, dropped, dds_lost, dds_rejected; dds_lost also counts the samples that never
// reached the recorder, from gaps in the writers' sequence numbers).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace datethin::recording {

inline constexpr int kFormatVersion = 1;

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Sample {
  std::string topic;
  std::int64_t source_time_ns = 0;   // the producer's stamp
  std::int64_t receive_time_ns = 0;  // wall clock at the recorder
  std::string writer;                // producer/instance of the header, plus the DDS writer handle
  std::uint64_t sequence_number = 0;
  std::vector<std::uint8_t> bytes;  // serialized sample (XCDR1 LE with encapsulation header)
};

struct TopicStats {
  std::uint64_t received = 0, written = 0, dropped = 0, dds_lost = 0, dds_rejected = 0;
};

struct TopicSummary {
  std::string name, type_name, qos;
  std::uint64_t count = 0, bytes = 0;
  std::int64_t first_receive_ns = 0, last_receive_ns = 0;
  TopicStats stats;
};

class Writer {
 public:
  explicit Writer(const std::string& path);  // creates or truncates
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void add_topic(const std::string& name, const std::string& type_name, const std::string& qos);
  void append(const std::vector<Sample>& batch);  // one transaction
  void set_stats(const std::string& topic, const TopicStats& stats);
  void set_meta(const std::string& key, const std::string& value);

 private:
  std::int64_t topic_id(const std::string& name) const;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  std::vector<std::pair<std::string, std::int64_t>> topics_;
  std::string path_;
};

class Reader {
 public:
  explicit Reader(const std::string& path);  // read-only; throws RecordingError naming the file
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  [[nodiscard]] std::vector<TopicSummary> topics() const;
  [[nodiscard]] std::optional<std::string> meta(const std::string& key) const;
  [[nodiscard]] std::uint64_t file_size_bytes() const;
  // Each topic's distinct writers (Sample::writer), sorted.
  [[nodiscard]] std::map<std::string, std::vector<std::string>> writers() const;
  // Samples in receive order, optionally only `topics`, from `start_offset_ns` after the first.
  // `visit` returns false to stop.
  void for_each(const std::vector<std::string>& topics, std::int64_t start_offset_ns,
                const std::function<bool(const Sample&)>& visit) const;

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace datethin::recording
