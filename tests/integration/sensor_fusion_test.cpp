// sensor-fusion against real topics: a rendered frame and a sonar reading in, TaskParameters out
// with the right task id and values close to the exact silhouette reference; a second frame of the
// same bunch is revision 2; a bad frame and a bad sonar reading end their task with a REJECTED
// outcome naming the problem (the bad-input tests cover every field and the recovery after); the
// live feed pairs by time; SIGINT exits 0.
#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "datethin/vision/perception.hpp"
#include "fusion_scene.hpp"
#include "fusion_under_test.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace db = datethin::bunch;
namespace dv = datethin::vision;

namespace {

// Each test's files live in its own temporary directory.
class SensorFusion : public datethin::test_support::TempDirTest {
 protected:
  [[nodiscard]] std::string config_file(const std::string& json) const {
    const auto path = temp_dir_ / "fusion.json";
    std::ofstream(path) << json;
    return path.string();
  }
};

}  // namespace

// sensor-fusion alone for one test, fed the rendered scene of seed 11 (kit/fusion_scene.hpp).
class RenderedFrames : public testing::Test {
 protected:
  void SetUp() override { ASSERT_NO_FATAL_FAILURE(rig_.wait_until_matched()); }

  // The scene's sonar reading for `bunch_id`, then its frame `sequence` showing `pixels`; returns
  // the frame's capture time.
  [[nodiscard]] std::int64_t send(std::uint64_t bunch_id, std::uint64_t sequence,
                                  std::vector<std::uint8_t>& pixels) {
    dds::Owned<datethin_SonarReading> sonar;
    fill_sonar(*sonar, scene_, bunch_id, runtime::wall_now_ns());
    rig_.sonars.write(*sonar);
    dds::Owned<datethin_CameraFrame> frame;
    fill_frame(*frame, scene_, bunch_id, sequence, pixels);
    rig_.frames.write(*frame);
    return frame->header.source_time_ns;
  }
  std::vector<dds::Owned<datethin_TaskParameters>> parameters_until(
      std::function<bool(const datethin_TaskParameters&)> wanted) {
    return rig_.parameters.collect(
        [&](const auto& v) {
          return std::any_of(v.begin(), v.end(), [&](const auto& p) { return wanted(*p); });
        },
        20s);
  }
  std::vector<dds::Owned<datethin_TaskOutcome>> outcomes_for(std::uint64_t task_id) {
    return outcomes_.collect([&](const auto& v) { return has_task(v, task_id); }, 20s);
  }

  FusionUnderTest rig_;
  Probe<datethin_TaskOutcome> outcomes_{rig_.participant};
  const Scene scene_{11};
  std::vector<std::uint8_t> pixels_ = bytes_of(scene_.image);
};

TEST_F(RenderedFrames, AFrameAndItsReadingGiveWhatTheOfflinePathMeasures) {
  const std::int64_t capture_time_ns = send(501, 1, pixels_);
  const auto got = parameters_until([](const auto& p) { return p.task_id == 501; });
  const datethin_TaskParameters* p = find_task(got, 501);
  ASSERT_NE(p, nullptr) << rig_.fusion.stderr_text();
  EXPECT_EQ(p->revision, 1U);
  EXPECT_EQ(p->bunch_id, 501U);
  EXPECT_EQ(p->kind, datethin_TASK_THINNING);
  EXPECT_EQ(p->whorl, datethin_WHORL_1);
  EXPECT_EQ(p->epoch, datethin_EPOCH_1);
  EXPECT_DOUBLE_EQ(p->fruitlet_load, 4321.0);
  EXPECT_DOUBLE_EQ(p->range_m, scene_.range_m);
  EXPECT_EQ(p->quality_flags, 0U);
  EXPECT_EQ(p->frame_sequence, 1U);
  EXPECT_EQ(p->capture_time_ns, capture_time_ns);
  EXPECT_EQ(dds::get_string(p->camera_id), "cam-test");
  EXPECT_NEAR(p->camera_pose.position_m.z, 1.2, 1e-12);
  const dv::CameraIntrinsics k = scene_.intrinsics();
  const double ref_ls =
      dv::pixels_to_cm(scene_.reference.along_axis_px, scene_.reference_depth_m, k);
  const double ref_ws =
      dv::pixels_to_cm(scene_.reference.across_axis_px, scene_.reference_depth_m, k);
  EXPECT_NEAR(p->spikelet_length_cm, ref_ls, 0.03 * ref_ls);
  // WS across the axis moves with AS: a degree turns a 90 cm bunch's width by about 1.6 cm, so one
  // bunch gets a wider bound than LS (the accuracy tests bound the median over many at 1.5 %).
  EXPECT_NEAR(p->spikelet_width_cm, ref_ws, 0.06 * ref_ws);
  // A single bunch: AS of a slender bunch moves by a few degrees with a pixel at a corner (the
  // accuracy tests bound the median over many bunches at 1 degree).
  EXPECT_NEAR(dv::angle_difference_deg(p->spikelet_angle_deg, scene_.reference.angle_deg), 0.0,
              4.0);
  // The service computes exactly what the offline path computes from the same frame and reading.
  dv::PerceptionInput offline_in;
  offline_in.bgr = scene_.image;
  offline_in.intrinsics = k;
  offline_in.base_T_camera = scene_.camera.base_T_camera;
  offline_in.range =
      dv::RangeMeasurement{.range_m = scene_.range_m,
                           .sensor_position_base_m = scene_.camera.base_T_camera.translation()};
  offline_in.whorl = 1;  // the frame's capture context
  offline_in.epoch = 1;
  const dv::PerceptionResult offline = dv::perceive(offline_in);
  EXPECT_NEAR(p->spikelet_length_cm, offline.spikelet_length_cm, 1e-6);
  EXPECT_NEAR(p->spikelet_width_cm, offline.spikelet_width_cm, 1e-6);
  EXPECT_NEAR(p->spikelet_angle_deg, offline.spikelet_angle_deg, 1e-6);
  const Eigen::Vector3d bp(p->bundling_point_m.x, p->bundling_point_m.y, p->bundling_point_m.z);
  EXPECT_LT((bp - scene_.bundling_point_m).norm(), 0.02)
      << "bundling point " << bp.transpose() << " truth " << scene_.bundling_point_m.transpose();
}

TEST_F(RenderedFrames, ANewerFrameOfTheSameBunchIsItsNextRevision) {
  (void)send(501, 1, pixels_);
  ASSERT_FALSE(parameters_until([](const auto& p) { return p.task_id == 501; }).empty())
      << rig_.fusion.stderr_text();
  dds::Owned<datethin_CameraFrame> frame;
  fill_frame(*frame, scene_, 501, 2, pixels_);
  rig_.frames.write(*frame);
  const auto got =
      parameters_until([](const auto& p) { return p.task_id == 501 && p.revision == 2; });
  EXPECT_TRUE(std::any_of(got.begin(), got.end(), [](const auto& p) {
    return p->task_id == 501 && p->revision == 2 && p->frame_sequence == 2;
  })) << rig_.fusion.stderr_text();
}

TEST_F(RenderedFrames, ShortPixelBytesEndTheBunchRejectedAtTheFusionStage) {
  std::vector<std::uint8_t> truncated(pixels_.begin(), pixels_.end() - 1000);
  (void)send(502, 1, truncated);
  const auto out = outcomes_for(502);
  const datethin_TaskOutcome* o = find_task(out, 502);
  ASSERT_NE(o, nullptr) << rig_.fusion.stderr_text();
  EXPECT_EQ(o->status, datethin_STATUS_REJECTED);
  EXPECT_EQ(o->stage, datethin_STAGE_FUSION);
  const std::string reason(dds::get_string(o->reason));
  EXPECT_THAT(reason, testing::HasSubstr("921600"));
  EXPECT_THAT(reason, testing::HasSubstr(std::to_string(truncated.size())));
}

TEST_F(RenderedFrames, ANonFiniteSonarRangeEndsItsBunchWithAnOutcome) {
  dds::Owned<datethin_SonarReading> sonar;
  fill_sonar(*sonar, scene_, 504, runtime::wall_now_ns());
  sonar->range_m = std::nan("");
  rig_.sonars.write(*sonar);
  const auto out = outcomes_for(504);
  const datethin_TaskOutcome* o = find_task(out, 504);
  ASSERT_NE(o, nullptr) << rig_.fusion.stderr_text();
  EXPECT_EQ(o->status, datethin_STATUS_REJECTED);
  EXPECT_THAT(std::string(dds::get_string(o->reason)),
              testing::AllOf(testing::HasSubstr("SonarReading"), testing::HasSubstr("range_m")));
}

TEST_F(RenderedFrames, StopsWithExitCodeZeroOnSigint) {
  // Up and running first: a matched writer could be our own probe's reader.
  const auto up = rig_.status.collect(
      [](const auto& v) {
        return !v.empty() && dds::get_string(v.back()->service) == "sensor-fusion";
      },
      20s);
  ASSERT_FALSE(up.empty()) << rig_.fusion.stderr_text();
  const auto st = rig_.fusion.stop();
  EXPECT_TRUE(st.exited);
  EXPECT_EQ(st.code, 0) << rig_.fusion.stderr_text();
}

TEST_F(SensorFusion, LiveFeedPairsByTimeAndRejectsFramesWithoutSonar) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  dds::Writer<datethin_CameraFrame> frames(participant);
  dds::Writer<datethin_SonarReading> sonars(participant);
  Probe<datethin_TaskParameters> parameters(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  const std::string config = config_file(R"({"pairing_window_s": 0.2, "sonar_wait_s": 0.5})");
  Process fusion(bin_path("sensor-fusion"), {"--config", config}, domain.id());
  ASSERT_TRUE(frames.wait_for_matched(1, 20s)) << fusion.stderr_text();
  ASSERT_TRUE(sonars.wait_for_matched(1, 20s));
  ASSERT_TRUE(outcomes.reader().wait_for_matched(1, 20s));

  const Scene scene(12);
  std::vector<std::uint8_t> bytes = bytes_of(scene.image);
  dds::Owned<datethin_CameraFrame> frame;
  fill_frame(*frame, scene, 0, 7, bytes);
  dds::Owned<datethin_SonarReading> sonar;
  fill_sonar(*sonar, scene, 0,
             frame->header.source_time_ns + 50'000'000);  // 50 ms later: inside the window
  sonars.write(*sonar);
  frames.write(*frame);
  auto got = parameters.collect([](const auto& v) { return !v.empty(); }, 20000ms);
  ASSERT_FALSE(got.empty()) << fusion.stderr_text();
  EXPECT_EQ(got.front()->bunch_id, 0U);
  EXPECT_NE(got.front()->task_id >> 63U, 0U);  // live ids have bit 63 set
  EXPECT_EQ(got.front()->frame_sequence, 7U);
  EXPECT_EQ(got.front()->revision, 1U);
  const std::uint64_t first_live_id = got.front()->task_id;

  // A frame 5 s after the only sonar reading: nothing pairs; rejected after sonar_wait_s.
  fill_frame(*frame, scene, 0, 8, bytes);
  frame->header.source_time_ns += 5'000'000'000;
  frames.write(*frame);
  auto out = outcomes.collect([](const auto& v) { return !v.empty(); }, 20000ms);
  ASSERT_FALSE(out.empty());
  EXPECT_NE(out.front()->task_id, first_live_id);
  EXPECT_EQ(out.front()->status, datethin_STATUS_REJECTED);
  EXPECT_THAT(std::string(dds::get_string(out.front()->reason)),
              testing::HasSubstr("no SonarReading"))
      << dds::get_string(out.front()->reason);

  const auto st = fusion.stop();
  EXPECT_TRUE(st.exited);
  EXPECT_EQ(st.code, 0) << fusion.stderr_text();
}
