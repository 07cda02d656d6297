#include "datethin/recording/mcap_recording.hpp"

#include "datethin/mcap/reader.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace datethin::recording {

namespace {

constexpr const char* kMetaRecord = "datethin.meta";
constexpr const char* kStatsRecord = "datethin.topic_stats";

std::string stats_text(const TopicStats& s) {
  return "received=" + std::to_string(s.received) + ",written=" + std::to_string(s.written) +
         ",dropped=" + std::to_string(s.dropped) + ",dds_lost=" + std::to_string(s.dds_lost) +
         ",dds_rejected=" + std::to_string(s.dds_rejected);
}

TopicStats parse_stats(const std::string& text) {
  TopicStats s;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = item.substr(0, eq);
    const std::uint64_t v = std::stoull(item.substr(eq + 1));
    if (key == "received") s.received = v;
    if (key == "written") s.written = v;
    if (key == "dropped") s.dropped = v;
    if (key == "dds_lost") s.dds_lost = v;
    if (key == "dds_rejected") s.dds_rejected = v;
  }
  return s;
}

mcap::WriterOptions recording_options(mcap::Compression compression) {
  mcap::WriterOptions o;
  o.library = "datethin recorder";
  o.compression = compression;
  // A batch ends its chunk; a large batch (a burst of frames) is cut at the default size too, so
  // each chunk is still in the cache when it is checksummed and written.
  return o;
}

}  // namespace

bool is_mcap(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[mcap::kMagic.size()] = {};
  in.read(magic, sizeof magic);
  return in.gcount() == static_cast<std::streamsize>(sizeof magic) &&
         std::memcmp(magic, mcap::kMagic.data(), sizeof magic) == 0;
}

McapWriter::McapWriter(const std::string& path, std::string idl_text, mcap::Compression compression)
    : out_(path, recording_options(compression)), idl_text_(std::move(idl_text)) {}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor reports nothing; call close()
  }
}

void McapWriter::add_topic(const std::string& name, const std::string& type_name,
                           const std::string& qos) {
  auto schema = schema_of_type_.find(type_name);
  if (schema == schema_of_type_.end())
    schema =
        schema_of_type_.emplace(type_name, out_.add_schema(type_name, "omgidl", idl_text_)).first;
  channel_of_topic_[name] = out_.add_channel(schema->second, name, "cdr", {{"qos_profile", qos}});
}

void McapWriter::append(const std::vector<Sample>& batch) {
  for (const Sample& s : batch) {
    const auto channel = channel_of_topic_.find(s.topic);
    if (channel == channel_of_topic_.end())
      throw RecordingError("recording: sample of unknown topic " + s.topic);
    out_.write(
        {.channel_id = channel->second,
         .sequence = static_cast<std::uint32_t>(s.sequence_number),
         .log_time_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(s.receive_time_ns, 0)),
         .publish_time_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(s.source_time_ns, 0)),
         .data = s.bytes});
  }
  out_.close_chunk();
}

void McapWriter::set_stats(const std::string& topic, const TopicStats& stats) {
  stats_[topic] = stats;
}

void McapWriter::set_meta(const std::string& key, const std::string& value) {
  out_.write_metadata({kMetaRecord, {{key, value}}});
}

void McapWriter::close() {
  if (closed_) return;
  closed_ = true;
  mcap::Metadata stats{kStatsRecord, {}};
  for (const auto& [topic, s] : stats_) stats.entries[topic] = stats_text(s);
  out_.write_metadata(stats);
  out_.close();
}

McapReader::McapReader(const std::string& path) : path_(path) {
  try {
    const mcap::Reader file(path);
    size_ = file.file_size_bytes();
    std::map<std::string, TopicSummary> by_topic;
    const mcap::Scan scan = file.scan([&](const mcap::Channel& c, const mcap::Message& m) {
      TopicSummary& t = by_topic[c.topic];
      const auto log_ns = static_cast<std::int64_t>(m.log_time_ns);
      t.first_receive_ns = t.count == 0 ? log_ns : std::min(t.first_receive_ns, log_ns);
      t.last_receive_ns = std::max(t.last_receive_ns, log_ns);
      ++t.count;
      t.bytes += m.data.size();
      return true;
    });
    complete_ = scan.complete;
    std::map<std::uint16_t, std::string> type_of_schema;
    for (const mcap::Schema& s : scan.schemas) type_of_schema[s.id] = s.name;
    for (const mcap::Channel& c : scan.channels) {
      TopicSummary& t = by_topic[c.topic];
      t.name = c.topic;
      t.type_name = type_of_schema[c.schema_id];
      if (const auto q = c.metadata.find("qos_profile"); q != c.metadata.end()) t.qos = q->second;
    }
    for (const mcap::Metadata& m : scan.metadata) {
      if (m.name == kMetaRecord)
        for (const auto& [k, v] : m.entries) meta_[k] = v;
      if (m.name == kStatsRecord)
        for (const auto& [topic, text] : m.entries) by_topic[topic].stats = parse_stats(text);
    }
    for (auto& [name, t] : by_topic) topics_.push_back(std::move(t));
  } catch (const mcap::FormatError& e) {
    throw RecordingError(std::string("recording ") + e.what());
  }
}

std::optional<std::string> McapReader::meta(const std::string& key) const {
  const auto it = meta_.find(key);
  if (it == meta_.end()) return std::nullopt;
  return it->second;
}

void McapReader::for_each(const std::vector<std::string>& topics, std::int64_t start_offset_ns,
                          const std::function<bool(const Sample&)>& visit) const {
  std::int64_t first = 0;
  for (const TopicSummary& t : topics_)
    if (t.count > 0) first = first == 0 ? t.first_receive_ns : std::min(first, t.first_receive_ns);
  const std::int64_t from_ns = start_offset_ns > std::numeric_limits<std::int64_t>::max() - first
                                   ? std::numeric_limits<std::int64_t>::max()
                                   : first + start_offset_ns;
  try {
    (void)mcap::Reader(path_).scan([&](const mcap::Channel& c, const mcap::Message& m) {
      if (!topics.empty() && std::find(topics.begin(), topics.end(), c.topic) == topics.end())
        return true;
      if (static_cast<std::int64_t>(m.log_time_ns) < from_ns) return true;
      Sample s;
      s.topic = c.topic;
      s.source_time_ns = static_cast<std::int64_t>(m.publish_time_ns);
      s.receive_time_ns = static_cast<std::int64_t>(m.log_time_ns);
      s.sequence_number = m.sequence;
      s.bytes.assign(m.data.begin(), m.data.end());
      return visit(s);
    });
  } catch (const mcap::FormatError& e) {
    throw RecordingError(std::string("recording ") + e.what());
  }
}

}  // namespace datethin::recording
