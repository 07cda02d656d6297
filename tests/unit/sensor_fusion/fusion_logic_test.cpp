// sensor-fusion's logic without DDS (FusionLogic): pairing by bunch id in either order, by source
// time within the window for live frames (closest reading wins), waiting and its timeout, revisions
// and stale frames, the end of a task, the capture context flag, and every kind of rejection with
// or without a TaskOutcome.
#include "fusion_logic.hpp"

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/vision/perception.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace db = datethin::bunch;
namespace df = datethin::fusion;
namespace dv = datethin::vision;
using datethin::dds::borrow;
using datethin::dds::get_string;
using datethin::dds::set_string;

namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSecond = 1'000'000'000;

// One rendered bunch at 320x240 and the camera that saw it.
struct Scene {
  db::PinholeCamera camera{db::PinholeCamera{}.resized(320, 240)};
  cv::Mat image;
  double range_m{};
  Scene() {
    const db::Bunch bunch = db::generate_bunch(db::Whorl::first, db::Epoch::first, 21);
    const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
    image = db::render_bunch(bunch, pose, camera);
    range_m = (db::bundling_point_base_m(bunch, pose) - camera.base_T_camera.translation()).norm();
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

datethin_Pose pose_of(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return {{t.translation().x(), t.translation().y(), t.translation().z()},
          {q.w(), q.x(), q.y(), q.z()}};
}

// A bgr8 frame of `bytes` (the caller keeps them alive).
datethin_CameraFrame frame(std::uint64_t bunch_id, std::uint64_t sequence, std::int64_t source_ns,
                           std::vector<std::uint8_t>& bytes) {
  const Scene& s = scene();
  datethin_CameraFrame f{};
  f.header.source_time_ns = source_ns;
  set_string(f.camera_id, "cam-unit");
  f.frame_sequence = sequence;
  f.bunch_id = bunch_id;
  f.context.whorl = datethin_WHORL_1;
  f.context.epoch = datethin_EPOCH_1;
  f.width_px = static_cast<std::uint32_t>(s.image.cols);
  f.height_px = static_cast<std::uint32_t>(s.image.rows);
  f.encoding = datethin_ENCODING_BGR8;
  f.intrinsics = {s.camera.fx_px, s.camera.fy_px, s.camera.cx_px, s.camera.cy_px, {0, 0, 0, 0, 0}};
  f.camera_pose = pose_of(s.camera.base_T_camera);
  borrow(f.pixels, bytes.data(), bytes.size());
  return f;
}

std::vector<std::uint8_t> scene_bytes() {
  const cv::Mat& m = scene().image;
  return {m.data, m.data + m.total() * m.elemSize()};
}

datethin_SonarReading sonar(std::uint64_t bunch_id, std::int64_t source_ns, double load) {
  datethin_SonarReading r{};
  r.header.source_time_ns = source_ns;
  set_string(r.sensor_id, "sonar-unit");
  r.bunch_id = bunch_id;
  r.range_m = scene().range_m;
  r.fruitlet_load_estimate = load;
  r.fruitlet_load_error_fraction = 0.1;
  r.sensor_pose = pose_of(scene().camera.base_T_camera);
  return r;
}

datethin_TaskOutcome outcome(std::uint64_t task_id) {
  datethin_TaskOutcome o{};
  o.task_id = task_id;
  o.status = datethin_STATUS_DONE;
  return o;
}

bool mentions(const datethin::dds::InputRefusal& r, const std::string& text) {
  return r.refusal.reason().find(text) != std::string::npos;
}

}  // namespace

TEST(FusionLogic, BunchIdPairsSonarThenFrameAndFrameThenSonar) {
  df::FusionLogic logic({});
  auto bytes = scene_bytes();
  EXPECT_TRUE(logic.on_sonar(sonar(7, 0, 4321.0), 0).parameters.empty());
  auto e = logic.on_frame(frame(7, 1, 10 * kMs, bytes), 10 * kMs);
  ASSERT_EQ(e.parameters.size(), 1U);
  EXPECT_TRUE(e.rejections.empty());
  const datethin_TaskParameters& p = e.parameters[0];
  EXPECT_EQ(p.task_id, 7U);
  EXPECT_EQ(p.bunch_id, 7U);
  EXPECT_EQ(p.revision, 1U);
  EXPECT_EQ(p.kind, datethin_TASK_THINNING);
  EXPECT_EQ(p.fruitlet_load, 4321.0);
  EXPECT_EQ(p.range_m, scene().range_m);
  EXPECT_EQ(p.capture_time_ns, 10 * kMs);
  EXPECT_EQ(p.frame_sequence, 1U);
  EXPECT_EQ(get_string(p.camera_id), "cam-unit");
  EXPECT_EQ(p.whorl, datethin_WHORL_1);
  EXPECT_EQ(p.quality_flags, 0U);
  EXPECT_GT(p.spikelet_length_cm, p.spikelet_width_cm);
  EXPECT_GT(p.spikelet_width_cm, 5.0);

  // The frame first: it waits, and the reading of its bunch releases it.
  e = logic.on_frame(frame(8, 2, 20 * kMs, bytes), 20 * kMs);
  EXPECT_TRUE(e.parameters.empty());
  EXPECT_EQ(logic.pending_frames(), 1U);
  EXPECT_TRUE(logic.on_sonar(sonar(9, 25 * kMs, 1.0), 25 * kMs).parameters.empty())
      << "another bunch's reading";
  e = logic.on_sonar(sonar(8, 30 * kMs, 1234.0), 30 * kMs);
  ASSERT_EQ(e.parameters.size(), 1U);
  EXPECT_EQ(e.parameters[0].task_id, 8U);
  EXPECT_EQ(e.parameters[0].fruitlet_load, 1234.0);
  EXPECT_EQ(logic.pending_frames(), 0U);
  EXPECT_EQ(logic.tasks_in_flight(), 2U);
}

TEST(FusionLogic, TaskParametersCarryPerceptionsFirstFruitletBundlingPointAndBoxInPixels) {
  // The library call sensor-fusion makes, on the same frame and range.
  const Scene& s = scene();
  dv::PerceptionInput in;
  in.bgr = s.image;
  in.intrinsics = {s.camera.fx_px, s.camera.fy_px, s.camera.cx_px, s.camera.cy_px, {}};
  in.base_T_camera = s.camera.base_T_camera;
  in.range = dv::RangeMeasurement{.range_m = s.range_m,
                                  .sensor_position_base_m = s.camera.base_T_camera.translation()};
  in.whorl = 1;  // the frame's capture context
  in.epoch = 1;
  const dv::PerceptionResult r = dv::perceive(in, {});
  ASSERT_TRUE(r.found);

  df::FusionLogic logic({});
  auto bytes = scene_bytes();
  (void)logic.on_sonar(sonar(7, 0, 4321.0), 0);
  const auto e = logic.on_frame(frame(7, 1, 10 * kMs, bytes), 10 * kMs);
  ASSERT_EQ(e.parameters.size(), 1U);
  const datethin_TaskParameters& p = e.parameters[0];
  EXPECT_NEAR(p.first_fruitlet_distance_cm, r.first_fruitlet_distance_cm, 1e-6);
  EXPECT_NEAR(p.bundling_point_px.u_px, r.bundling_point_px.x(), 1e-6);
  EXPECT_NEAR(p.bundling_point_px.v_px, r.bundling_point_px.y(), 1e-6);
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE("corner " + std::to_string(i));
    EXPECT_NEAR(p.box_corners_px[i].u_px, r.rectangle.corners_image[i].x, 1e-3);
    EXPECT_NEAR(p.box_corners_px[i].v_px, r.rectangle.corners_image[i].y, 1e-3);
  }
  EXPECT_GT(p.bundling_point_px.u_px, 0.0) << "a bundling point inside the image";
  EXPECT_EQ(p.quality_flags, r.quality_flags);
}

TEST(FusionLogic, AWaitingFrameKeepsItsPixelsAfterTheSampleIsGone) {
  // A frame paired at once is measured on the sample's own bytes; one that waits must have copied
  // them, since DDS reuses the sample's memory after the callback.
  df::FusionLogic logic({});
  auto bytes = scene_bytes();
  logic.on_sonar(sonar(7, 0, 1.0), 0);
  const auto direct = logic.on_frame(frame(7, 1, 10 * kMs, bytes), 10 * kMs);
  ASSERT_EQ(direct.parameters.size(), 1U);

  auto waiting_bytes = scene_bytes();
  EXPECT_TRUE(logic.on_frame(frame(8, 2, 20 * kMs, waiting_bytes), 20 * kMs).parameters.empty());
  std::fill(waiting_bytes.begin(), waiting_bytes.end(),
            std::uint8_t{0});  // the sample's memory, reused
  waiting_bytes.clear();
  waiting_bytes.shrink_to_fit();
  const auto later = logic.on_sonar(sonar(8, 30 * kMs, 1.0), 30 * kMs);
  ASSERT_EQ(later.parameters.size(), 1U);
  EXPECT_EQ(later.parameters[0].spikelet_length_cm, direct.parameters[0].spikelet_length_cm);
  EXPECT_EQ(later.parameters[0].spikelet_width_cm, direct.parameters[0].spikelet_width_cm);
  EXPECT_EQ(later.parameters[0].spikelet_angle_deg, direct.parameters[0].spikelet_angle_deg);
  EXPECT_EQ(later.parameters[0].quality_flags, 0U);
}

TEST(FusionLogic, AFrameWithoutItsReadingIsRejectedAfterTheWaitWithAnOutcome) {
  df::FusionLogic logic({});
  auto bytes = scene_bytes();
  EXPECT_TRUE(logic.on_frame(frame(11, 1, 0, bytes), 0).rejections.empty());
  EXPECT_TRUE(logic.tick(999 * kMs).rejections.empty()) << "still within sonar_wait_s";
  const auto e = logic.tick(kSecond);
  ASSERT_EQ(e.rejections.size(), 1U);
  const datethin::dds::InputRefusal& r = e.rejections[0];
  EXPECT_EQ(r.input, "CameraFrame");
  EXPECT_TRUE(mentions(r, "no SonarReading for bunch 11")) << r.refusal.reason();
  ASSERT_TRUE(r.outcome.has_value());
  EXPECT_EQ(r.outcome->task_id, 11U);
  EXPECT_EQ(r.outcome->status, datethin_STATUS_REJECTED);
  EXPECT_EQ(r.outcome->stage, datethin_STAGE_FUSION);
  EXPECT_EQ(r.outcome->bunch_id, 11U);
  EXPECT_THAT(std::string(get_string(r.outcome->reason)),
              testing::HasSubstr("CameraFrame: no SonarReading"));
  EXPECT_EQ(logic.pending_frames(), 0U);
}

TEST(FusionLogic, LiveFramesPairWithTheClosestReadingInsideTheWindow) {
  df::FusionLogic logic({});  // window 0.2 s
  auto bytes = scene_bytes();
  (void)logic.on_sonar(sonar(0, 1000 * kMs, 100.0), 0);
  (void)logic.on_sonar(sonar(0, 1500 * kMs, 200.0), 0);
  (void)logic.on_sonar(sonar(0, 1600 * kMs, 300.0), 0);
  auto e = logic.on_frame(frame(0, 5, 1530 * kMs, bytes), 0);
  ASSERT_EQ(e.parameters.size(), 1U);
  EXPECT_EQ(e.parameters[0].fruitlet_load, 200.0) << "1.5 s is closer to 1.53 s than 1.6 s";
  EXPECT_EQ(e.parameters[0].task_id, df::live_task_id("cam-unit", 5));
  EXPECT_EQ(e.parameters[0].task_id >> 63U, 1U);
  EXPECT_EQ(e.parameters[0].bunch_id, 0U);
  // 1.19 s: the 1.0 s reading is 0.19 s away, inside the window.
  e = logic.on_frame(frame(0, 6, 1190 * kMs, bytes), 0);
  ASSERT_EQ(e.parameters.size(), 1U);
  EXPECT_EQ(e.parameters[0].fruitlet_load, 100.0);
  // 2.0 s: 0.4 s from the newest reading, outside: waits, then is rejected naming the window.
  e = logic.on_frame(frame(0, 7, 2000 * kMs, bytes), 0);
  EXPECT_TRUE(e.parameters.empty());
  // A reading that arrives later but was taken at 2.1 s pairs with it.
  e = logic.on_sonar(sonar(0, 2100 * kMs, 400.0), 10 * kMs);
  ASSERT_EQ(e.parameters.size(), 1U);
  EXPECT_EQ(e.parameters[0].fruitlet_load, 400.0);
  EXPECT_EQ(e.parameters[0].frame_sequence, 7U);
  e = logic.on_frame(frame(0, 8, 9000 * kMs, bytes), 0);
  e = logic.tick(2 * kSecond);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_TRUE(mentions(e.rejections[0], "no SonarReading within 0.2"))
      << e.rejections[0].refusal.reason();
  ASSERT_TRUE(e.rejections[0].outcome.has_value());
  EXPECT_EQ(e.rejections[0].outcome->task_id, df::live_task_id("cam-unit", 8));
}

TEST(FusionLogic, LiveTaskIdsKeepCameraAndSequenceApartFromBunchIds) {
  EXPECT_EQ(df::live_task_id("a", 1) >> 63U, 1U);
  EXPECT_EQ(df::live_task_id("a", 1) & ((1ULL << 39U) - 1), 1U);
  EXPECT_NE(df::live_task_id("a", 1), df::live_task_id("b", 1));
  EXPECT_NE(df::live_task_id("a", 1), df::live_task_id("a", 2));
  EXPECT_EQ(df::live_task_id("a", 1), df::live_task_id("a", 1));
}

TEST(FusionLogic, RevisionsGrowStaleFramesAreRefusedAndAnOutcomeEndsTheTask) {
  df::FusionLogic logic({});
  auto bytes = scene_bytes();
  (void)logic.on_sonar(sonar(3, 0, 10.0), 0);
  EXPECT_EQ(logic.on_frame(frame(3, 1, 100 * kMs, bytes), 0).parameters.at(0).revision, 1U);
  EXPECT_EQ(logic.on_frame(frame(3, 2, 200 * kMs, bytes), 0).parameters.at(0).revision, 2U);
  // Captured before the last estimate: refused, but the task goes on (no outcome).
  auto e = logic.on_frame(frame(3, 3, 150 * kMs, bytes), 0);
  EXPECT_TRUE(e.parameters.empty());
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_TRUE(mentions(e.rejections[0], "stale frame for task 3"))
      << e.rejections[0].refusal.reason();
  EXPECT_FALSE(e.rejections[0].outcome.has_value());
  EXPECT_EQ(logic.on_frame(frame(3, 4, 300 * kMs, bytes), 0).parameters.at(0).revision, 3U);

  // The task's outcome: its TaskParameters instance is disposed, revision and reading forgotten.
  e = logic.on_outcome(outcome(3), 0);
  ASSERT_EQ(e.disposed.size(), 1U);
  EXPECT_EQ(e.disposed[0], 3U);
  EXPECT_EQ(logic.tasks_in_flight(), 0U);
  e = logic.on_frame(frame(3, 5, 400 * kMs, bytes), 0);
  EXPECT_TRUE(e.parameters.empty()) << "the reading went with the task";
  e = logic.on_sonar(sonar(3, 400 * kMs, 11.0), 0);
  ASSERT_EQ(e.parameters.size(), 1U);
  EXPECT_EQ(e.parameters[0].revision, 1U);
  // An outcome of a task never seen disposes nothing; one for a waiting frame drops it.
  EXPECT_TRUE(logic.on_outcome(outcome(99), 0).disposed.empty());
  (void)logic.on_frame(frame(12, 1, 0, bytes), 0);
  EXPECT_EQ(logic.pending_frames(), 1U);
  EXPECT_TRUE(logic.on_outcome(outcome(12), 0).disposed.empty());
  EXPECT_EQ(logic.pending_frames(), 0U);
  EXPECT_TRUE(logic.tick(10 * kSecond).rejections.empty());
}

TEST(FusionLogic, AFrameStillInFlightWhenItsTaskEndedGetsNoSecondOutcome) {
  // A swaying bunch: frames keep coming at the camera rate; one arrives just after the outcome.
  df::FusionLogic logic({});
  auto bytes = scene_bytes();
  (void)logic.on_sonar(sonar(5, 0, 10.0), 0);
  ASSERT_EQ(logic.on_frame(frame(5, 1, 0, bytes), 0).parameters.size(), 1U);
  (void)logic.on_outcome(outcome(5), 100 * kMs);
  EXPECT_TRUE(logic.on_frame(frame(5, 2, 110 * kMs, bytes), 110 * kMs).parameters.empty())
      << "its reading is gone";
  const auto e = logic.tick(110 * kMs + kSecond);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_TRUE(mentions(e.rejections[0], "ended while its frame waited"))
      << e.rejections[0].refusal.reason();
  EXPECT_FALSE(e.rejections[0].outcome.has_value()) << "the task already has its one outcome";
  // After sonar_keep_s the ended task is forgotten: a new frame of that bunch is a new task again.
  (void)logic.tick(100 * kMs + 31 * kSecond);
  (void)logic.on_frame(frame(5, 3, 32 * kSecond, bytes), 32 * kSecond);
  const auto later = logic.tick(34 * kSecond);
  ASSERT_EQ(later.rejections.size(), 1U);
  EXPECT_TRUE(later.rejections[0].outcome.has_value());
}

TEST(FusionLogic, UnknownContextIsFlagged) {
  df::FusionLogic logic({});
  auto bytes = scene_bytes();
  (void)logic.on_sonar(sonar(4, 0, 10.0), 0);
  auto f = frame(4, 1, 0, bytes);
  f.context.epoch = datethin_EPOCH_UNKNOWN;
  const auto e = logic.on_frame(f, 0);
  ASSERT_EQ(e.parameters.size(), 1U);
  EXPECT_EQ(e.parameters[0].quality_flags,
            static_cast<std::uint32_t>(datethin_QUALITY_CONTEXT_UNKNOWN));
}

TEST(FusionLogic, BadFramesAreRejectedWithAReasonAndAnOutcome) {
  df::FusionLogic logic({});
  auto bytes = scene_bytes();
  (void)logic.on_sonar(sonar(20, 0, 10.0), 0);
  std::vector<std::uint8_t> truncated(bytes.begin(), bytes.end() - 100);
  std::vector<std::uint8_t> black(bytes.size(), 0);
  struct Case {
    std::string name;
    datethin_CameraFrame f;
    std::string reason;
  };
  std::vector<Case> cases;
  cases.push_back({"truncated", frame(20, 1, 0, truncated), std::to_string(truncated.size())});
  auto f = frame(20, 1, 0, bytes);
  f.encoding = static_cast<datethin_ImageEncoding>(9);
  cases.push_back({"encoding", f, "unknown encoding 9"});
  f = frame(20, 1, 0, bytes);
  f.width_px = 100000;
  cases.push_back({"size", f, "impossible frame size 100000x240"});
  f = frame(20, 1, 0, bytes);
  f.intrinsics.fx_px = -1.0;
  cases.push_back({"intrinsics", f, "f"});
  f = frame(20, 1, 0, bytes);
  f.camera_pose.orientation.w = 3.0;
  cases.push_back({"pose", f, "unit quaternion"});
  f = frame(20, 1, 0, bytes);
  f.encoding = datethin_ENCODING_PNG;
  cases.push_back({"png", f, "png"});
  cases.push_back({"black", frame(20, 1, 0, black), "no spikelets found"});
  for (const auto& c : cases) {
    const auto e = logic.on_frame(c.f, 0);
    EXPECT_TRUE(e.parameters.empty()) << c.name;
    ASSERT_EQ(e.rejections.size(), 1U) << c.name;
    const datethin::dds::InputRefusal& r = e.rejections[0];
    EXPECT_EQ(r.input, "CameraFrame") << c.name;
    EXPECT_TRUE(mentions(r, c.reason)) << c.name << ": " << r.refusal.reason();
    ASSERT_TRUE(r.outcome.has_value()) << c.name;
    EXPECT_EQ(r.outcome->task_id, 20U);
    EXPECT_EQ(r.outcome->status, datethin_STATUS_REJECTED);
  }
  // The service keeps going: the next good frame of the bunch is measured.
  EXPECT_EQ(logic.on_frame(frame(20, 2, 0, bytes), 0).parameters.size(), 1U);
}

TEST(FusionLogic, BadSonarReadingsAreRejectedWithAnOutcomeOnlyWhenTheyNameABunch) {
  df::FusionLogic logic({});
  auto r = sonar(30, 0, 10.0);
  r.range_m = std::nan("");
  auto e = logic.on_sonar(r, 0);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_TRUE(mentions(e.rejections[0], "range_m")) << e.rejections[0].refusal.reason();
  ASSERT_TRUE(e.rejections[0].outcome.has_value());
  EXPECT_EQ(e.rejections[0].outcome->task_id, 30U);
  EXPECT_THAT(std::string(get_string(e.rejections[0].outcome->reason)),
              testing::HasSubstr("SonarReading"));

  r = sonar(0, 0, 10.0);
  r.range_m = 60.0;  // above max_sonar_range_m
  e = logic.on_sonar(r, 0);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_FALSE(e.rejections[0].outcome.has_value()) << "a live reading has no task";
  r = sonar(0, 0, -5.0);
  EXPECT_TRUE(mentions(logic.on_sonar(r, 0).rejections.at(0), "fruitlet_load_estimate"));
  r = sonar(0, 0, 5.0);
  r.fruitlet_load_error_fraction = 2.0;
  EXPECT_TRUE(mentions(logic.on_sonar(r, 0).rejections.at(0), "fruitlet_load_error_fraction"));
  // None of them was kept: a live frame finds no reading.
  auto bytes = scene_bytes();
  EXPECT_TRUE(logic.on_frame(frame(0, 1, 0, bytes), 0).parameters.empty());
}

TEST(FusionLogic, TooManyWaitingFramesRejectTheOldestAndOldReadingsAreForgotten) {
  df::FusionConfig config;
  config.max_pending_frames = 2;
  config.sonar_keep_s = 5.0;
  df::FusionLogic logic(config);
  auto bytes = scene_bytes();
  (void)logic.on_frame(frame(41, 1, 0, bytes), 0);
  (void)logic.on_frame(frame(42, 1, 0, bytes), 0);
  const auto e = logic.on_frame(frame(43, 1, 0, bytes), 0);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].outcome->task_id, 41U);
  EXPECT_TRUE(mentions(e.rejections[0], "too many frames waiting"))
      << e.rejections[0].refusal.reason();
  EXPECT_EQ(logic.pending_frames(), 2U);

  df::FusionLogic keeping(config);
  (void)keeping.on_sonar(sonar(50, 0, 10.0), 0);
  (void)keeping.tick(5 * kSecond);
  EXPECT_EQ(keeping.on_frame(frame(50, 1, 0, bytes), 5 * kSecond).parameters.size(), 1U)
      << "kept 5 s";
  (void)keeping.on_sonar(sonar(51, 0, 10.0), 0);
  (void)keeping.tick(5 * kSecond + 1);
  EXPECT_TRUE(keeping.on_frame(frame(51, 1, 0, bytes), 5 * kSecond + 1).parameters.empty())
      << "forgotten after 5 s";
}
