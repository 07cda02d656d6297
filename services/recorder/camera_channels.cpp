#include "camera_channels.hpp"

#include "datethin/dds/fields.hpp"
#include "datethin/dds/geometry.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/foxglove/images.hpp"

#include <cmath>

namespace datethin::recorder {

namespace {

// Frames and tasks kept for the annotations that come after them; a recording has thousands, the
// annotations come within seconds of their frame.
constexpr std::size_t kKeptFrames = 256;
constexpr std::size_t kKeptTasks = 1024;

const char* encoding_name(datethin_ImageEncoding e) {
  switch (dds::enum_raw(e)) {
    case datethin_ENCODING_MONO8:
      return "mono8";
    case datethin_ENCODING_PNG:
      return "png";
    case datethin_ENCODING_JPEG:
      return "jpeg";
    default:
      return "bgr8";
  }
}

// The pinhole image of `point_m` (base frame) for a camera at `pose` (x right, y down, z forward);
// nullopt behind the camera. Distortion is left out: zero for synthetic frames, a few pixels at
// most for a calibrated live camera near the image centre.
std::optional<foxglove::PixelPoint> project(const datethin_Vector3& point_m,
                                            const datethin_Pose& pose,
                                            const datethin_CameraIntrinsics& k) {
  const Eigen::Vector3d in_camera = dds::to_eigen(pose.orientation).normalized().conjugate() *
                                    (dds::to_eigen(point_m) - dds::to_eigen(pose.position_m));
  if (!(in_camera.z() > 1e-6)) return std::nullopt;
  return foxglove::PixelPoint{k.fx_px * in_camera.x() / in_camera.z() + k.cx_px,
                              k.fy_px * in_camera.y() / in_camera.z() + k.cy_px};
}

template <class Map>
void keep_at_most(Map& m, std::size_t n) {
  while (m.size() > n) m.erase(m.begin());
}

}  // namespace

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
  const std::string camera(dds::get_string(f.camera_id));
  const foxglove::Image image{.time_ns = f.header.source_time_ns,
                              .frame_id = camera,
                              .encoding = encoding_name(f.encoding),
                              .width_px = f.width_px,
                              .height_px = f.height_px,
                              .data = dds::view(f.pixels)};
  const bool compressed = foxglove::is_compressed(image.encoding);
  const std::uint16_t id =
      channel("/camera/" + camera + (compressed ? "/image/compressed" : "/image"),
              compressed ? "foxglove.CompressedImage" : "foxglove.RawImage", camera);
  const std::string text = foxglove::image_message(image).dump();
  out_.write({.channel_id = id,
              .sequence = static_cast<std::uint32_t>(f.frame_sequence),
              .log_time_ns = log_time_ns,
              .publish_time_ns =
                  static_cast<std::uint64_t>(std::max<std::int64_t>(f.header.source_time_ns, 0)),
              .data = {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}});
  ++images_;
  frames_[{camera, f.frame_sequence}] =
      Frame{camera, f.header.source_time_ns, f.intrinsics, f.camera_pose};
  keep_at_most(frames_, kKeptFrames);
}

void CameraChannels::on_task(const datethin_TaskParameters& t, std::uint64_t log_time_ns) {
  const std::string camera(dds::get_string(t.camera_id));
  const auto frame = frames_.find({camera, t.frame_sequence});
  if (frame == frames_.end()) return;  // its frame is not in the recording
  Task& task = tasks_[t.task_id];
  task = Task{frame->second, t};
  task.frame.time_ns = t.capture_time_ns;
  keep_at_most(tasks_, kKeptTasks);
  write_annotations(task, nullptr, log_time_ns);
}

void CameraChannels::on_meta(const datethin_MetaParameters& m, std::uint64_t log_time_ns) {
  const auto task = tasks_.find(m.task_id);
  if (task == tasks_.end() || m.kind != datethin_TASK_THINNING) return;
  write_annotations(task->second, &m.goal_m, log_time_ns);
}

void CameraChannels::write_annotations(const Task& task, const datethin_Vector3* cut_point_m,
                                       std::uint64_t log_time_ns) {
  const datethin_TaskParameters& p = task.parameters;
  foxglove::Annotations a;
  a.time_ns = task.frame.time_ns;
  for (const datethin_PixelPoint& c : p.box_corners_px) a.box.push_back({c.u_px, c.v_px});
  a.bundling_point = foxglove::PixelPoint{p.bundling_point_px.u_px, p.bundling_point_px.v_px};
  if (cut_point_m != nullptr)
    a.cut_point = project(*cut_point_m, task.frame.pose, task.frame.intrinsics);
  const std::uint16_t id = channel("/camera/" + task.frame.camera_id + "/annotations",
                                   "foxglove.ImageAnnotations", task.frame.camera_id);
  const std::string text = foxglove::annotations_message(a).dump();
  out_.write({.channel_id = id,
              .sequence = static_cast<std::uint32_t>(annotations_),
              .log_time_ns = log_time_ns,
              .publish_time_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(a.time_ns, 0)),
              .data = {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}});
  ++annotations_;
}

}  // namespace datethin::recorder
