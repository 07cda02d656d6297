#include "camera_channels.hpp"

#include "datethin/dds/foxglove.hpp"
#include "datethin/foxglove/images.hpp"

#include <algorithm>

namespace datethin::recorder {

std::uint16_t CameraChannels::channel(const std::string& topic, const std::string& schema_name,
                                      const std::string& camera_id) {
  if (const auto c = channels_.find(topic); c != channels_.end()) return c->second;
  auto s = schemas_.find(schema_name);
  if (s == schemas_.end()) {
    const foxglove::Schema schema =
        schema_name == "foxglove.CompressedImage" ? foxglove::compressed_image_schema()
        : schema_name == "foxglove.RawImage"      ? foxglove::raw_image_schema()
                                                  : foxglove::image_annotations_schema();
    s = schemas_
            .emplace(schema_name,
                     out_.add_schema(std::string(schema.name), std::string(schema.encoding),
                                     std::string(schema.text)))
            .first;
  }
  return channels_[topic] = out_.add_channel(s->second, topic, "json", {{"camera_id", camera_id}});
}

void CameraChannels::on_frame(const datethin_CameraFrame& f, std::uint64_t log_time_ns) {
  const foxglove::Image image = dds::foxglove_image(f);
  const bool compressed = foxglove::is_compressed(image.encoding);
  const std::uint16_t id =
      channel("/camera/" + image.frame_id + (compressed ? "/image/compressed" : "/image"),
              compressed ? "foxglove.CompressedImage" : "foxglove.RawImage", image.frame_id);
  const std::string text = foxglove::image_message(image).dump();
  out_.write({.channel_id = id,
              .sequence = static_cast<std::uint32_t>(f.frame_sequence),
              .log_time_ns = log_time_ns,
              .publish_time_ns =
                  static_cast<std::uint64_t>(std::max<std::int64_t>(f.header.source_time_ns, 0)),
              .data = {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}});
  ++images_;
  dds::annotate_frame(annotator_, f);
}

void CameraChannels::on_task(const datethin_TaskParameters& t, std::uint64_t log_time_ns) {
  if (const auto a = dds::annotate_task(annotator_, t)) write_annotations(*a, log_time_ns);
}

void CameraChannels::on_meta(const datethin_MetaParameters& m, std::uint64_t log_time_ns) {
  if (const auto a = dds::annotate_cut(annotator_, m)) write_annotations(*a, log_time_ns);
}

void CameraChannels::write_annotations(const foxglove::CameraAnnotations& a,
                                       std::uint64_t log_time_ns) {
  const std::uint16_t id =
      channel("/camera/" + a.camera_id + "/annotations", "foxglove.ImageAnnotations", a.camera_id);
  const std::string text = foxglove::annotations_message(a.annotations).dump();
  out_.write({.channel_id = id,
              .sequence = static_cast<std::uint32_t>(annotations_),
              .log_time_ns = log_time_ns,
              .publish_time_ns =
                  static_cast<std::uint64_t>(std::max<std::int64_t>(a.annotations.time_ns, 0)),
              .data = {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}});
  ++annotations_;
}

}  // namespace datethin::recorder
