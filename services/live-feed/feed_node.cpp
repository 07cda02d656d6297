#include "feed_node.hpp"

#include <cmath>

#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"

namespace datethin::live {
namespace {

constexpr auto kTickPeriod = std::chrono::milliseconds(5);
constexpr std::int64_t kWaitLogPeriodNs = 5'000'000'000;
constexpr std::size_t kMaxImageBytes = 50331648;  // MAX_IMAGE_BYTES of the contract

datethin_Pose to_pose(const Eigen::Isometry3d& pose) {
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  datethin_Pose out{};
  out.position_m = {pose.translation().x(), pose.translation().y(), pose.translation().z()};
  out.orientation = {q.w(), q.x(), q.y(), q.z()};
  return out;
}

}  // namespace

LiveFeedNode::LiveFeedNode(dds::ServiceNode& node, FeedSettings settings,
                           std::unique_ptr<FrameSource> source,
                           std::map<std::uint64_t, SonarRow> sonar)
    : node_(node),
      settings_(std::move(settings)),
      source_(std::move(source)),
      sonar_(std::move(sonar)),
      frame_writer_(node.create_writer<datethin_CameraFrame>()),
      sonar_writer_(node.create_writer<datethin_SonarReading>()) {
  node_.every(kTickPeriod, [this] { tick(); });
  node_.set_state(datethin_SERVICE_RUNNING);
  node_.log().info(
      "\"live feed ready\" source={} sonar_readings={} rate_hz={} count={} whorl={} epoch={} "
      "camera_id={}",
      source_->describe(), sonar_.size(), settings_.options.rate_hz, settings_.options.count,
      settings_.options.whorl, settings_.options.epoch, settings_.camera_id);
}

int LiveFeedNode::exit_code() const {
  return published_ > 0 || !finished_ ? 0 : 1;
}

bool LiveFeedNode::ready_to_start() {
  const std::uint32_t wanted = settings_.options.wait_matched;
  if (wanted == 0) return true;
  if (frame_writer_.matched() >= wanted && (sonar_.empty() || sonar_writer_.matched() >= wanted))
    return true;
  const std::int64_t now = runtime::monotonic_now_ns();
  if (now >= next_wait_log_ns_) {
    node_.log().info("\"waiting for readers\" CameraFrame={} SonarReading={} wanted={}",
                     frame_writer_.matched(), sonar_writer_.matched(), wanted);
    next_wait_log_ns_ = now + kWaitLogPeriodNs;
  }
  return false;
}

void LiveFeedNode::tick() {
  const std::int64_t now = runtime::monotonic_now_ns();
  if (finished_) {
    if (now - finished_ns_ >= static_cast<std::int64_t>(settings_.options.linger_s * 1e9))
      node_.stop();
    return;
  }
  if (!started_) {
    if (!ready_to_start()) return;
    started_ = true;
    start_ns_ = now;
  }
  const double period_ns = 1e9 / settings_.options.rate_hz;
  // One frame per tick at most: a slow source (a camera) sets its own pace below the rate.
  if (static_cast<double>(now - start_ns_) >= static_cast<double>(sequence_) * period_ns)
    publish_next();
  node_.set_counter("frames.published", published_);
}

void LiveFeedNode::publish_next() {
  const std::uint64_t limit = settings_.options.count;
  if (limit > 0 && sequence_ >= limit) return finish("count reached");
  std::optional<CapturedFrame> captured;
  try {
    captured = source_->next();
  } catch (const std::exception& e) {
    node_.error(std::string("frame source: ") + e.what());
    return finish("source failed");
  }
  for (; skipped_reported_ < source_->skipped.size(); ++skipped_reported_) {
    node_.drop("frames", 1, source_->skipped[skipped_reported_]);
  }
  if (!captured) return finish("source exhausted");
  const std::uint64_t sequence = ++sequence_;
  if (captured->bytes.size() > kMaxImageBytes) {
    node_.drop("frames", 1,
               captured->origin + ": " + std::to_string(captured->bytes.size()) +
                   " bytes, more than a CameraFrame holds");
    return;
  }

  const FrameIntrinsics k =
      intrinsics_for(settings_.intrinsics, captured->width_px, captured->height_px);
  const datethin_Pose camera_pose = to_pose(settings_.base_T_camera);
  // The sonar reading first: sensor-fusion finds it when the frame arrives.
  if (const auto it = sonar_.find(sequence); it != sonar_.end()) {
    datethin_SonarReading reading{};
    dds::set_string(reading.sensor_id, settings_.sonar_id);
    reading.bunch_id = 0;
    reading.frame_sequence = sequence;
    reading.range_m = it->second.range_m;
    reading.fruitlet_load_estimate = it->second.fruitlet_load;
    reading.fruitlet_load_error_fraction = it->second.error_fraction;
    Eigen::Isometry3d base_T_sonar = settings_.base_T_camera;
    base_T_sonar.translation() += settings_.sonar_offset_m;
    reading.sensor_pose = to_pose(base_T_sonar);
    node_.publish(sonar_writer_, reading);
  }
  datethin_CameraFrame frame{};
  dds::set_string(frame.camera_id, settings_.camera_id);
  frame.frame_sequence = sequence;
  frame.bunch_id = 0;
  frame.context.whorl = static_cast<datethin_Whorl>(settings_.options.whorl);
  frame.context.epoch = static_cast<datethin_Epoch>(settings_.options.epoch);
  dds::set_string(frame.context.tree_label, settings_.options.tree_label);
  dds::set_string(frame.context.row_label, settings_.options.row_label);
  frame.width_px = static_cast<std::uint32_t>(captured->width_px);
  frame.height_px = static_cast<std::uint32_t>(captured->height_px);
  frame.encoding = static_cast<datethin_ImageEncoding>(captured->encoding);
  frame.intrinsics.fx_px = k.fx_px;
  frame.intrinsics.fy_px = k.fy_px;
  frame.intrinsics.cx_px = k.cx_px;
  frame.intrinsics.cy_px = k.cy_px;
  for (std::size_t i = 0; i < k.distortion.size(); ++i)
    frame.intrinsics.distortion[i] = k.distortion[i];
  frame.camera_pose = camera_pose;
  dds::borrow(frame.pixels, captured->bytes.data(), captured->bytes.size());
  if (node_.publish(frame_writer_, frame)) {
    ++published_;
    node_.log().debug("\"frame published\" sequence={} origin={} size={}x{} bytes={}", sequence,
                      captured->origin, captured->width_px, captured->height_px,
                      captured->bytes.size());
  }
}

void LiveFeedNode::finish(const std::string& why) {
  finished_ = true;
  finished_ns_ = runtime::monotonic_now_ns();
  std::size_t unused = 0;
  for (const auto& [frame, row] : sonar_) unused += frame > sequence_ ? 1 : 0;
  node_.log().info(
      "\"feed finished\" reason={} frames_published={} frames_skipped={} sonar_rows_unused={}", why,
      published_, source_->skipped.size(), unused);
  node_.set_counter("frames.published", published_);
}

}  // namespace datethin::live
