// recorder export --format mcap: the recording as an MCAP file the robotics tools open. One schema
// per type (the IDL text, encoding omgidl, named by the type), one channel per topic (message
// encoding cdr: the recorded bytes unchanged; the topic's QoS profile and its writers in the
// channel metadata); log time = the receive wall time, publish time = the producer's source time.
#include "camera_channels.hpp"
#include "recorder.hpp"

#include "datethin/dds/contract.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/idl_text.hpp"
#include "datethin/mcap/writer.hpp"
#include "datethin/recording/recording.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <ostream>
#include <stdexcept>

namespace datethin::recorder {

mcap::Compression compression_named(const std::string& name) {
  if (name == "zstd") return mcap::Compression::zstd;
  if (name == "lz4") return mcap::Compression::lz4;
  if (name == "none") return mcap::Compression::none;
  throw std::invalid_argument("--compression " + name + ": zstd, lz4 or none");
}

namespace {

std::uint64_t time_or_zero(std::int64_t ns) {
  return ns > 0 ? static_cast<std::uint64_t>(ns) : 0;
}

// Schemas and channels for every topic of the recording, topics with no samples too.
std::map<std::string, std::uint16_t> add_channels(const recording::Reader& rec, mcap::Writer& out) {
  const auto writers = rec.writers();
  std::map<std::string, std::uint16_t> schema_of_type, channel_of_topic;
  for (const recording::TopicSummary& t : rec.topics()) {
    auto schema = schema_of_type.find(t.type_name);
    if (schema == schema_of_type.end())
      schema =
          schema_of_type
              .emplace(t.type_name, out.add_schema(t.type_name, "omgidl", std::string(kIdlText)))
              .first;
    const auto w = writers.find(t.name);
    const nlohmann::json writer_list = w != writers.end() ? w->second : std::vector<std::string>{};
    channel_of_topic[t.name] = out.add_channel(
        schema->second, t.name, "cdr", {{"qos_profile", t.qos}, {"writers", writer_list.dump()}});
  }
  return channel_of_topic;
}

// CameraFrame, TaskParameters and MetaParameters also go to the cameras' Foxglove channels.
void feed_cameras(CameraChannels& cameras, const recording::Sample& s, std::uint64_t log_time_ns) {
  if (s.topic != "CameraFrame" && s.topic != "TaskParameters" && s.topic != "MetaParameters")
    return;
  const auto* type = dds::find_topic_type(s.topic);
  dds::ErasedSample sample(*type);
  if (!dds::deserialize_sample(*type, s.bytes, sample.get())) return;  // still in its cdr channel
  if (s.topic == "CameraFrame")
    cameras.on_frame(*static_cast<const datethin_CameraFrame*>(sample.get()), log_time_ns);
  else if (s.topic == "TaskParameters")
    cameras.on_task(*static_cast<const datethin_TaskParameters*>(sample.get()), log_time_ns);
  else
    cameras.on_meta(*static_cast<const datethin_MetaParameters*>(sample.get()), log_time_ns);
}

}  // namespace

int export_mcap(const ExportOptions& options, std::ostream& log) {
  const recording::Reader rec(options.file);
  dds::require_contract(rec, options.file);
  mcap::WriterOptions writer_options;
  writer_options.library = "datethin recorder";
  writer_options.compression = compression_named(options.compression);
  mcap::Writer out(options.out, writer_options);
  const auto channel_of_topic = add_channels(rec, out);
  CameraChannels cameras(out);
  rec.for_each({}, 0, [&](const recording::Sample& s) {
    const auto channel = channel_of_topic.find(s.topic);
    if (channel == channel_of_topic.end()) return true;  // a sample of a topic not in its table
    out.write({.channel_id = channel->second,
               .sequence = static_cast<std::uint32_t>(s.sequence_number),
               .log_time_ns = time_or_zero(s.receive_time_ns),
               .publish_time_ns = time_or_zero(s.source_time_ns),
               .data = s.bytes});
    feed_cameras(cameras, s, time_or_zero(s.receive_time_ns));
    return true;
  });
  out.close();
  const mcap::Statistics& st = out.statistics();
  log << "export: " << st.message_count << " messages on " << st.channel_count << " channels in "
      << st.chunk_count << " chunks to " << options.out << " (" << cameras.images()
      << " frames as Foxglove images, " << cameras.annotations() << " annotations; "
      << out.bytes_written() << " bytes, compression " << options.compression << ")\n";
  return 0;
}

}  // namespace datethin::recorder
