#pragma once
// A recording as an MCAP file (`recorder record --format mcap`): the topics, samples, meta and
// per-topic statistics of the SQLite recording (recording.hpp), in the file the robotics tools
// open. Each batch ends a chunk (a large one is cut into chunks of 4 MiB), so a recorder killed
// with SIGKILL leaves every batch but the one in flight; the reader reads such a file to its last
// whole chunk and says it is incomplete. Meta entries are Metadata records named "datethin.meta"
// (written as they are set), the statistics one named "datethin.topic_stats" (at close).

#include "datethin/mcap/writer.hpp"
#include "datethin/recording/recording.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace datethin::recording {

// True when `path` starts with the MCAP magic.
[[nodiscard]] bool is_mcap(const std::string& path);

class McapWriter {
 public:
  // Creates `path`; every type's schema carries `idl_text` (encoding omgidl). Chunks are zstd
  // unless `compression` says otherwise (the ingest bench writes them uncompressed).
  McapWriter(const std::string& path, std::string idl_text,
             mcap::Compression compression = mcap::Compression::zstd);
  ~McapWriter();  // close() if not closed
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  void add_topic(const std::string& name, const std::string& type_name, const std::string& qos);
  void append(const std::vector<Sample>& batch);  // its messages, then its chunk closed
  void set_stats(const std::string& topic, const TopicStats& stats);  // written at close
  void set_meta(const std::string& key, const std::string& value);    // written at once
  void close();

 private:
  mcap::Writer out_;
  std::string idl_text_;
  std::map<std::string, std::uint16_t> schema_of_type_, channel_of_topic_;
  std::map<std::string, TopicStats> stats_;
  bool closed_ = false;
};

// Reads an MCAP recording with the interface of recording::Reader. The writer of each sample is
// not in an MCAP message: Sample::writer is empty.
class McapReader {
 public:
  explicit McapReader(const std::string& path);  // throws RecordingError naming the file

  [[nodiscard]] std::vector<TopicSummary> topics() const { return topics_; }
  [[nodiscard]] std::optional<std::string> meta(const std::string& key) const;
  [[nodiscard]] std::uint64_t file_size_bytes() const { return size_; }
  // False for a file cut short (a recorder killed before it closed the file).
  [[nodiscard]] bool complete() const { return complete_; }
  void for_each(const std::vector<std::string>& topics, std::int64_t start_offset_ns,
                const std::function<bool(const Sample&)>& visit) const;

 private:
  std::string path_;
  std::uint64_t size_ = 0;
  bool complete_ = false;
  std::vector<TopicSummary> topics_;
  std::map<std::string, std::string> meta_;
};

// Calls `use(reader)` with the reader of `path`'s format (McapReader or the SQLite Reader) and
// returns what it returns: what reads a recording reads either format.
template <class Use>
auto with_recording(const std::string& path, const Use& use) {
  if (is_mcap(path)) return use(McapReader(path));
  return use(Reader(path));
}

}  // namespace datethin::recording
