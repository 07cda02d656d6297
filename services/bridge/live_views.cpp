#include "live_views.hpp"

#include "datethin/dds/foxglove.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <string_view>

namespace datethin::bridge {

namespace {

// Plans kept for arms that start them later; an arm takes a plan within seconds.
constexpr std::size_t kKeptPlans = 64;
// A long motion's executed path, thinned beyond this many points.
constexpr std::size_t kMaxExecutedPoints = 4096;
// Paths as drawn: a point only where the tool has moved this far from the last one. ArmState comes
// at the arm's control rate (about 2000 a second at a 20x clock) and a Trajectory has a waypoint
// every 10 ms; at 2 mm a half-metre cut is some 250 points, and a scene stays a few kilobytes.
constexpr double kPathStepM = 0.002;

bool far_enough(const std::vector<foxglove::Point3>& path, const foxglove::Point3& p) {
  if (path.empty()) return true;
  const foxglove::Point3& q = path.back();
  const double dx = p.x_m - q.x_m, dy = p.y_m - q.y_m, dz = p.z_m - q.z_m;
  return dx * dx + dy * dy + dz * dz >= kPathStepM * kPathStepM;
}

foxglove::Point3 point(const datethin_Vector3& v) {
  return {v.x, v.y, v.z};
}

// The frame's pixels as JPEG (or PNG/JPEG as they came); empty when they do not match its size.
std::vector<std::uint8_t> compressed(const foxglove::Image& image, int quality) {
  if (foxglove::is_compressed(image.encoding)) return {image.data.begin(), image.data.end()};
  const int channels = image.encoding == "mono8" ? 1 : 3;
  if (image.width_px == 0 || image.height_px == 0 ||
      image.data.size() != std::size_t{image.width_px} * image.height_px * channels)
    return {};
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-const-cast): cv::Mat takes void*, imencode reads it
  const cv::Mat pixels(static_cast<int>(image.height_px), static_cast<int>(image.width_px),
                       channels == 1 ? CV_8UC1 : CV_8UC3,
                       const_cast<std::uint8_t*>(image.data.data()));
  std::vector<std::uint8_t> out;
  cv::imencode(".jpg", pixels, out, {cv::IMWRITE_JPEG_QUALITY, quality});
  return out;
}

}  // namespace

std::string image_topic(const std::string& camera_id) {
  return "/camera/" + camera_id + "/image/compressed";
}
std::string annotations_topic(const std::string& camera_id) {
  return "/camera/" + camera_id + "/annotations";
}
std::string tool_paths_topic(const std::string& arm_id) {
  return "/arm/" + arm_id + "/tool_paths";
}

std::string counter_name(const std::string& topic) {
  const auto between = [&](std::string_view head,
                           std::string_view tail) -> std::optional<std::string> {
    if (topic.size() <= head.size() + tail.size() || topic.compare(0, head.size(), head) != 0 ||
        topic.compare(topic.size() - tail.size(), tail.size(), tail) != 0)
      return std::nullopt;
    return topic.substr(head.size(), topic.size() - head.size() - tail.size());
  };
  if (const auto id = between("/camera/", "/image/compressed")) return "image." + *id;
  if (const auto id = between("/camera/", "/annotations")) return "annotations." + *id;
  if (const auto id = between("/arm/", "/tool_paths")) return "tool_paths." + *id;
  return topic;
}

std::optional<LiveMessage> LiveViews::on_frame(const datethin_CameraFrame& f,
                                               const Wanted& wanted) {
  dds::annotate_frame(annotator_, f);
  foxglove::Image image = dds::foxglove_image(f);
  const std::string topic = image_topic(image.frame_id);
  if (!wanted(topic, foxglove::compressed_image_schema())) return std::nullopt;
  const std::vector<std::uint8_t> bytes = compressed(image, jpeg_quality_);
  if (bytes.empty()) return std::nullopt;
  if (!foxglove::is_compressed(image.encoding)) image.encoding = "jpeg";
  image.data = bytes;
  nlohmann::json m = foxglove::image_message(image);
  m["source_wall_time_ns"] = f.header.wall_time_ns;
  return LiveMessage{topic, m.dump()};
}

std::optional<LiveMessage> LiveViews::annotations(
    const std::optional<foxglove::CameraAnnotations>& a, const Wanted& wanted) const {
  if (!a) return std::nullopt;
  const std::string topic = annotations_topic(a->camera_id);
  if (!wanted(topic, foxglove::image_annotations_schema())) return std::nullopt;
  return LiveMessage{topic, foxglove::annotations_message(a->annotations).dump()};
}

std::optional<LiveMessage> LiveViews::on_task(const datethin_TaskParameters& t,
                                              const Wanted& wanted) {
  return annotations(dds::annotate_task(annotator_, t), wanted);
}

std::optional<LiveMessage> LiveViews::on_meta(const datethin_MetaParameters& m,
                                              const Wanted& wanted) {
  return annotations(dds::annotate_cut(annotator_, m), wanted);
}

void LiveViews::on_trajectory(const datethin_Trajectory& t) {
  Plan plan{{}, point(t.goal_m)};
  const auto waypoints = dds::view(t.waypoints);
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const foxglove::Point3 p = point(waypoints[i].position_m);
    if (far_enough(plan.path, p) || i + 1 == waypoints.size()) plan.path.push_back(p);
  }
  plans_[t.task_id] = std::move(plan);
  while (plans_.size() > kKeptPlans) plans_.erase(plans_.begin());
}

std::optional<LiveMessage> LiveViews::on_arm_state(const datethin_ArmState& s,
                                                   std::int64_t wall_now_ns, const Wanted& wanted) {
  const std::string arm_id(dds::get_string(s.arm_id));
  Arm& arm = arms_[arm_id];
  const bool new_task = s.active_task_id != 0 && s.active_task_id != arm.task_id;
  if (new_task) {
    arm.task_id = s.active_task_id;
    arm.executed.clear();
  }
  if (s.active_task_id != 0) {
    if (arm.executed.size() >= kMaxExecutedPoints) {  // keep every other point
      for (std::size_t i = 0; 2 * i < arm.executed.size(); ++i)
        arm.executed[i] = arm.executed[2 * i];
      arm.executed.resize((arm.executed.size() + 1) / 2);
    }
    if (const foxglove::Point3 p = point(s.tool_pose.position_m); far_enough(arm.executed, p))
      arm.executed.push_back(p);
  }
  const std::string topic = tool_paths_topic(arm_id);
  if (!wanted(topic, foxglove::scene_update_schema()) || arm.task_id == 0) return std::nullopt;
  if (!new_task && wall_now_ns - arm.last_scene_ns < kScenePeriodNs) return std::nullopt;
  arm.last_scene_ns = wall_now_ns;
  foxglove::ToolPaths paths{.time_ns = s.header.source_time_ns,
                            .frame_id = "base",
                            .task_id = arm.task_id,
                            .planned = {},
                            .executed = arm.executed,
                            .goal = std::nullopt};
  if (const auto plan = plans_.find(arm.task_id); plan != plans_.end()) {
    paths.planned = plan->second.path;
    paths.goal = plan->second.goal;
  }
  return LiveMessage{topic, foxglove::tool_paths_message(paths).dump()};
}

}  // namespace datethin::bridge
