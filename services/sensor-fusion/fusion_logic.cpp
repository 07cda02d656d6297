#include "fusion_logic.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "datethin/dds/checks.hpp"
#include "datethin/dds/geometry.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/dds/task_outcome.hpp"
#include "datethin/runtime/validate.hpp"

namespace datethin::fusion {

// The library's quality bits are the contract's.
static_assert(vision::quality::kCutByBorder == datethin_QUALITY_CUT_BY_BORDER);
static_assert(vision::quality::kFewSpikeletPixels == datethin_QUALITY_FEW_SPIKELET_PIXELS);
static_assert(vision::quality::kRangeImplausible == datethin_QUALITY_RANGE_IMPLAUSIBLE);
static_assert(vision::quality::kNoSonar == datethin_QUALITY_NO_SONAR);
static_assert(vision::quality::kContextUnknown == datethin_QUALITY_CONTEXT_UNKNOWN);
static_assert(vision::quality::kFirstFruitletUnmeasured ==
              datethin_QUALITY_FIRST_FRUITLET_UNMEASURED);
static_assert(vision::quality::kAxisAboveHorizontal == datethin_QUALITY_AXIS_ABOVE_HORIZONTAL);

runtime::ConfigSchema config_schema() {
  return runtime::ConfigSchema()
      .number("pairing_window_s", 0.2,
              "live feed (bunch_id 0): a sonar reading pairs with a frame whose source "
              "time is at most this far from its own",
              0.0, 10.0)
      .number("sonar_wait_s", 1.0,
              "how long a frame waits for its sonar reading before it is rejected", 0.0, 60.0)
      .number("sonar_keep_s", 30.0,
              "how long a sonar reading stays available for frames of its bunch", 0.1, 3600.0)
      .integer("max_pending_frames", 16,
               "frames waiting for a sonar reading; the oldest is rejected beyond", 1, 1000)
      .integer("max_width_px", 4096, "widest frame accepted", 16, 16384)
      .integer("max_height_px", 4096, "tallest frame accepted", 16, 16384)
      .number("max_sonar_range_m", 50.0, "sonar ranges above this are rejected as invalid", 0.1,
              1000.0)
      .number("min_plausible_range_m", 0.3, "ranges below this give QUALITY_RANGE_IMPLAUSIBLE", 0.0,
              100.0)
      .number("max_plausible_range_m", 5.0, "ranges above this give QUALITY_RANGE_IMPLAUSIBLE", 0.0,
              1000.0);
}

FusionConfig fusion_config(const runtime::Config& config) {
  FusionConfig c;
  c.pairing_window_s = config.number("pairing_window_s");
  c.sonar_wait_s = config.number("sonar_wait_s");
  c.sonar_keep_s = config.number("sonar_keep_s");
  c.max_pending_frames = static_cast<std::size_t>(config.integer("max_pending_frames"));
  c.limits.max_width_px = static_cast<int>(config.integer("max_width_px"));
  c.limits.max_height_px = static_cast<int>(config.integer("max_height_px"));
  c.max_sonar_range_m = config.number("max_sonar_range_m");
  c.min_plausible_range_m = config.number("min_plausible_range_m");
  c.max_plausible_range_m = config.number("max_plausible_range_m");
  return c;
}

std::uint64_t live_task_id(std::string_view camera_id, std::uint64_t frame_sequence) {
  std::uint32_t h = 2166136261U;
  for (const char c : camera_id) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 16777619U;
  }
  const std::uint64_t camera_bits = (static_cast<std::uint64_t>(h) & 0xFFFFFFULL) << 39U;
  return (1ULL << 63U) | camera_bits | (frame_sequence & ((1ULL << 39U) - 1ULL));
}

namespace {

constexpr std::size_t kMaxLiveSonar = 256;

// By reference and by raw value: an out-of-range enum from the wire must not be loaded as the
// enum type (UB; UBSan's "load of value 9").
std::optional<vision::Encoding> encoding_of(const datethin_ImageEncoding& e) {
  switch (dds::enum_raw(e)) {
    case datethin_ENCODING_BGR8:
      return vision::Encoding::bgr8;
    case datethin_ENCODING_MONO8:
      return vision::Encoding::mono8;
    case datethin_ENCODING_PNG:
      return vision::Encoding::png;
    case datethin_ENCODING_JPEG:
      return vision::Encoding::jpeg;
    default:
      return std::nullopt;
  }
}

std::int64_t seconds_to_ns(double s) {
  return static_cast<std::int64_t>(s * 1e9);
}

runtime::Refusal fusion_refusal(runtime::RefusalCode code, std::string reason,
                                std::string counter = {}) {
  return {runtime::Stage::fusion, code, std::move(reason), std::move(counter)};
}
runtime::Refusal invalid_frame(std::string reason) {
  return fusion_refusal(runtime::RefusalCode::invalid_input, std::move(reason));
}

}  // namespace

FusionLogic::FusionLogic(FusionConfig config, vision::PerceptionParams params)
    : config_(config), params_(std::move(params)) {}

void FusionLogic::refuse(std::string_view input, std::uint64_t task_id, std::uint64_t bunch_id,
                         std::int64_t capture_time_ns, runtime::Refusal refusal,
                         FusionEvents& events) const {
  dds::InputRefusal r(std::string(input), std::move(refusal));
  if (task_id != 0) {  // 0: no task to end (a live sonar reading)
    const Task* task = tasks_.payload(task_id);
    r.outcome = dds::task_outcome({.task_id = task_id,
                                   .revision = task != nullptr ? task->revision : 0,
                                   .kind = datethin_TASK_THINNING,
                                   .status = datethin_STATUS_REJECTED,
                                   .stage = datethin_STAGE_FUSION,
                                   .reason = std::string(input) + ": " + r.refusal.reason(),
                                   .bunch_id = bunch_id,
                                   .capture_time_ns = capture_time_ns});
  }
  events.rejections.push_back(std::move(r));
}

std::uint64_t task_id_of(const datethin_CameraFrame& f) {
  return f.bunch_id != 0 ? f.bunch_id
                         : live_task_id(dds::get_string(f.camera_id), f.frame_sequence);
}

FusionEvents FusionLogic::on_sonar(const datethin_SonarReading& r, std::int64_t now_ns) {
  FusionEvents events;
  runtime::Validator v(runtime::Stage::fusion);
  if (const auto bad = dds::find_non_finite(r)) v.check(false, "non-finite value in " + *bad);
  const auto& q = r.sensor_pose.orientation;
  const auto& p = r.sensor_pose.position_m;
  v.positive("range_m", r.range_m)
      .in_range("range_m", r.range_m, 0.0, config_.max_sonar_range_m)
      .in_range("fruitlet_load_estimate", r.fruitlet_load_estimate, 0.0,
                runtime::limits::kMaxFruitletLoad)
      .in_range("fruitlet_load_error_fraction", r.fruitlet_load_error_fraction, 0.0, 1.0)
      .distance_at_most("sensor_pose.position_m", p.x, p.y, p.z,
                        runtime::limits::kMaxDistanceFromBaseM)
      .unit_quaternion("sensor_pose.orientation", q.w, q.x, q.y, q.z);
  if (!v.ok()) {
    refuse("SonarReading", r.bunch_id, r.bunch_id, r.header.source_time_ns, *v.refusal(), events);
    return events;
  }
  if (const auto it = sonar_by_bunch_.find(r.bunch_id);
      r.bunch_id != 0 && it != sonar_by_bunch_.end() &&
      r.header.source_time_ns <= it->second.source_time_ns) {
    // Not the task's end: the newer reading in hand stays in use.
    const bool duplicate = r.header.source_time_ns == it->second.source_time_ns;
    events.rejections.emplace_back(
        "SonarReading",
        fusion_refusal(
            duplicate ? runtime::RefusalCode::duplicate_sample : runtime::RefusalCode::stale_sample,
            std::string(duplicate ? "duplicate" : "stale") + " SonarReading for bunch " +
                std::to_string(r.bunch_id) + ": " +
                (duplicate ? "the same source time as the reading in use"
                           : "taken before the reading in use"),
            duplicate ? "duplicate_sonar" : "stale_sonar"));
    return events;
  }
  Sonar s;
  s.range_m = r.range_m;
  s.fruitlet_load = r.fruitlet_load_estimate;
  s.position_base_m = dds::to_eigen(r.sensor_pose.position_m);
  s.source_time_ns = r.header.source_time_ns;
  s.received_ns = now_ns;
  s.bunch_id = r.bunch_id;
  if (r.bunch_id != 0) {
    sonar_by_bunch_[r.bunch_id] = s;
  } else {
    live_sonar_.push_back(s);
    while (live_sonar_.size() > kMaxLiveSonar) live_sonar_.pop_front();
  }
  // Frames that waited for this reading.
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (const auto m = match(*it)) {
      Frame f = std::move(*it);
      it = pending_.erase(it);
      process(f, *m, events);
    } else {
      ++it;
    }
  }
  return events;
}

std::optional<FusionLogic::Sonar> FusionLogic::match(const Frame& frame) const {
  if (frame.bunch_id != 0) {
    const auto it = sonar_by_bunch_.find(frame.bunch_id);
    if (it == sonar_by_bunch_.end()) return std::nullopt;
    return it->second;
  }
  // Live: the reading closest in source time, within the window.
  const std::int64_t window_ns = seconds_to_ns(config_.pairing_window_s);
  const Sonar* best = nullptr;
  std::int64_t best_gap = std::numeric_limits<std::int64_t>::max();
  for (const auto& s : live_sonar_) {
    const std::int64_t gap = std::abs(s.source_time_ns - frame.capture_time_ns);
    if (gap <= window_ns && gap < best_gap) {
      best = &s;
      best_gap = gap;
    }
  }
  if (best == nullptr) return std::nullopt;
  return *best;
}

namespace {
// Numbers and enums first: a NaN names its field, and an unknown enum is never loaded as one.
std::optional<runtime::Refusal> check_frame_fields(const datethin_CameraFrame& f) {
  if (const auto bad = dds::find_non_finite(f)) return invalid_frame(*bad + " is not finite");
  runtime::Validator v(runtime::Stage::fusion);
  dds::known_enum(v, "context.whorl", f.context.whorl, "a Whorl");
  dds::known_enum(v, "context.epoch", f.context.epoch, "an Epoch");
  const auto& q = f.camera_pose.orientation;
  const auto& p = f.camera_pose.position_m;
  v.unit_quaternion("camera_pose.orientation", q.w, q.x, q.y, q.z)
      .distance_at_most("camera_pose.position_m", p.x, p.y, p.z,
                        runtime::limits::kMaxDistanceFromBaseM);
  return v.refusal();
}

vision::CameraIntrinsics intrinsics_of(const datethin_CameraIntrinsics& in) {
  return {
      in.fx_px,
      in.fy_px,
      in.cx_px,
      in.cy_px,
      {in.distortion[0], in.distortion[1], in.distortion[2], in.distortion[3], in.distortion[4]}};
}

// The camera's pose in the base frame (the orientation normalized: checked unit before).
Eigen::Isometry3d camera_pose_in_base(const datethin_Pose& p) {
  const Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = dds::to_eigen(p.position_m);
  return t;
}
}  // namespace

runtime::Result<vision::DecodedFrame> FusionLogic::decode(const datethin_CameraFrame& f) const {
  const auto encoding = encoding_of(f.encoding);
  if (!encoding)
    return invalid_frame("unknown encoding " + std::to_string(dds::enum_raw(f.encoding)));
  if (f.width_px > static_cast<std::uint32_t>(config_.limits.max_width_px) ||
      f.height_px > static_cast<std::uint32_t>(config_.limits.max_height_px)) {
    return invalid_frame("impossible frame size " + std::to_string(f.width_px) + "x" +
                         std::to_string(f.height_px));
  }
  const auto bytes = dds::view(f.pixels);
  vision::DecodedFrame decoded =
      vision::decode_frame({{bytes.data(), bytes.size()},
                            static_cast<int>(f.width_px),
                            static_cast<int>(f.height_px),
                            *encoding},
                           config_.limits, vision::PixelOwnership::borrow);
  if (!decoded.ok()) return invalid_frame(decoded.error);
  return decoded;
}

std::optional<runtime::Refusal> FusionLogic::stale_frame(const Frame& frame) const {
  const auto verdict = tasks_.verdict(frame.task_id, frame.capture_time_ns);
  if (verdict != runtime::RevisionVerdict::stale && verdict != runtime::RevisionVerdict::duplicate)
    return std::nullopt;
  // Not the task's end: a newer (or this same) estimate exists.
  const bool duplicate = verdict == runtime::RevisionVerdict::duplicate;
  return fusion_refusal(
      duplicate ? runtime::RefusalCode::duplicate_sample : runtime::RefusalCode::stale_sample,
      std::string(duplicate ? "duplicate" : "stale") + " frame for task " +
          std::to_string(frame.task_id) +
          (duplicate ? ": captured at the same time as the last estimate"
                     : ": captured before the last estimate"),
      duplicate ? "duplicate_frames" : "stale_frames");
}

FusionEvents FusionLogic::on_frame(const datethin_CameraFrame& f, std::int64_t now_ns) {
  FusionEvents events;
  Frame frame;
  frame.bunch_id = f.bunch_id;
  frame.camera_id = std::string(dds::get_string(f.camera_id));
  frame.frame_sequence = f.frame_sequence;
  frame.task_id = task_id_of(f);
  frame.capture_time_ns = f.header.source_time_ns;
  frame.camera_pose = f.camera_pose;
  const auto reject = [&](runtime::Refusal refusal) {
    refuse("CameraFrame", frame.task_id, frame.bunch_id, frame.capture_time_ns, std::move(refusal),
           events);
    return events;
  };
  if (auto refused = check_frame_fields(f)) return reject(std::move(*refused));
  frame.whorl = f.context.whorl;
  frame.epoch = f.context.epoch;
  runtime::Result<vision::DecodedFrame> decoded = decode(f);
  if (!decoded) return reject(decoded.refusal());
  const vision::CameraIntrinsics k = intrinsics_of(f.intrinsics);
  if (const std::string bad = vision::check_intrinsics(k, decoded->bgr.cols, decoded->bgr.rows);
      !bad.empty()) {
    return reject(invalid_frame(bad));
  }
  if (auto stale = stale_frame(frame)) {
    events.rejections.emplace_back("CameraFrame", std::move(*stale));
    return events;
  }
  frame.input.bgr = decoded->bgr;
  frame.input.grey = decoded->was_mono;
  frame.input.intrinsics = k;
  frame.input.base_T_camera = camera_pose_in_base(f.camera_pose);
  frame.deadline_ns = now_ns + seconds_to_ns(config_.sonar_wait_s);
  if (const auto m = match(frame)) {
    process(frame, *m, events);
    return events;
  }
  // Waiting for its sonar reading: the frame outlives the sample, so it needs pixels of its own.
  if (decoded->borrowed) frame.input.bgr = decoded->bgr.clone();
  wait_for_sonar(std::move(frame), events);
  return events;
}

void FusionLogic::wait_for_sonar(Frame frame, FusionEvents& events) {
  if (pending_.size() >= config_.max_pending_frames) {
    Frame old = std::move(pending_.front());
    pending_.pop_front();
    refuse("CameraFrame", old.task_id, old.bunch_id, old.capture_time_ns,
           fusion_refusal(runtime::RefusalCode::busy,
                          "too many frames waiting for sonar readings (" +
                              std::to_string(config_.max_pending_frames) + ")"),
           events);
  }
  pending_.push_back(std::move(frame));
}

void FusionLogic::process(Frame& frame, const Sonar& sonar, FusionEvents& events) {
  vision::PerceptionInput& in = frame.input;
  in.range = vision::RangeMeasurement{.range_m = sonar.range_m,
                                      .sensor_position_base_m = sonar.position_base_m,
                                      .min_plausible_m = config_.min_plausible_range_m,
                                      .max_plausible_m = config_.max_plausible_range_m};
  // The capture context selects perception's calibration (bundling point, FD).
  if (frame.whorl != datethin_WHORL_UNKNOWN && frame.epoch != datethin_EPOCH_UNKNOWN) {
    in.whorl = static_cast<int>(dds::enum_raw(frame.whorl));
    in.epoch = static_cast<int>(dds::enum_raw(frame.epoch));
  }
  const vision::PerceptionResult r = vision::perceive(in, params_);
  if (!r.found) {
    refuse("CameraFrame", frame.task_id, frame.bunch_id, frame.capture_time_ns,
           fusion_refusal(runtime::RefusalCode::not_found, "no spikelets found in the frame (" +
                                                               std::to_string(r.spikelet_pixels) +
                                                               " spikelet pixels)"),
           events);
    return;
  }
  Task& task = tasks_.record(frame.task_id, frame.capture_time_ns);
  ++task.revision;

  datethin_TaskParameters out{};
  out.task_id = frame.task_id;
  out.revision = task.revision;
  out.kind = datethin_TASK_THINNING;
  out.bunch_id = frame.bunch_id;
  out.whorl = frame.whorl;
  out.epoch = frame.epoch;
  out.fruitlet_load = sonar.fruitlet_load;
  out.spikelet_length_cm = r.spikelet_length_cm;
  out.spikelet_width_cm = r.spikelet_width_cm;
  out.spikelet_angle_deg = r.spikelet_angle_deg;
  out.first_fruitlet_distance_cm = r.first_fruitlet_distance_cm;
  out.bundling_point_px = {r.bundling_point_px.x(), r.bundling_point_px.y()};
  for (std::size_t i = 0; i < r.rectangle.corners_image.size(); ++i) {
    out.box_corners_px[i] = {r.rectangle.corners_image[i].x, r.rectangle.corners_image[i].y};
  }
  out.bundling_point_m = dds::to_idl(r.bundling_point_base_m);
  out.camera_pose = frame.camera_pose;
  out.range_m = sonar.range_m;
  std::uint32_t flags = r.quality_flags;
  if (frame.whorl == datethin_WHORL_UNKNOWN || frame.epoch == datethin_EPOCH_UNKNOWN) {
    flags |= vision::quality::kContextUnknown;
  }
  out.quality_flags = flags;
  dds::set_string(out.camera_id, frame.camera_id);
  out.frame_sequence = frame.frame_sequence;
  out.capture_time_ns = frame.capture_time_ns;
  events.parameters.push_back(out);
}

FusionEvents FusionLogic::on_outcome(const datethin_TaskOutcome& outcome, std::int64_t now_ns) {
  FusionEvents events;
  const std::uint64_t id = outcome.task_id;
  if (tasks_.is_open(id)) {
    // The task has ended: its TaskParameters instance leaves the writer's history. The book
    // forgets it (a later frame of the bunch starts it over); ended_at_ns_ remembers it a while.
    events.disposed.push_back(id);
    tasks_.forget(id);
  }
  if (id < (1ULL << 63U)) sonar_by_bunch_.erase(id);
  ended_at_ns_[id] = now_ns;
  std::erase_if(pending_, [id](const Frame& f) { return f.task_id == id; });
  return events;
}

FusionEvents FusionLogic::tick(std::int64_t now_ns) {
  FusionEvents events;
  while (!pending_.empty() && pending_.front().deadline_ns <= now_ns) {
    Frame f = std::move(pending_.front());
    pending_.pop_front();
    if (ended_at_ns_.contains(f.task_id)) {
      // The task already has its outcome: refuse the frame, but publish no second TaskOutcome.
      events.rejections.emplace_back(
          "CameraFrame", fusion_refusal(runtime::RefusalCode::task_ended,
                                        "task " + std::to_string(f.task_id) +
                                            " ended while its frame waited for a SonarReading"));
      continue;
    }
    refuse("CameraFrame", f.task_id, f.bunch_id, f.capture_time_ns,
           fusion_refusal(runtime::RefusalCode::timed_out,
                          (f.bunch_id != 0
                               ? "no SonarReading for bunch " + std::to_string(f.bunch_id)
                               : "no SonarReading within " +
                                     std::to_string(config_.pairing_window_s) + " s of the frame") +
                              " after waiting " + std::to_string(config_.sonar_wait_s) + " s"),
           events);
  }
  const std::int64_t keep_ns = seconds_to_ns(config_.sonar_keep_s);
  std::erase_if(sonar_by_bunch_,
                [&](const auto& kv) { return now_ns - kv.second.received_ns > keep_ns; });
  std::erase_if(ended_at_ns_, [&](const auto& kv) { return now_ns - kv.second > keep_ns; });
  while (!live_sonar_.empty() && now_ns - live_sonar_.front().received_ns > keep_ns)
    live_sonar_.pop_front();
  return events;
}

}  // namespace datethin::fusion
