// datethin-live-feed against real topics: a directory of rendered PNG files and a sonar CSV go
// through the live feed and sensor-fusion, and the TaskParameters that come out carry live task ids
// (no bunch ids: paired by time), the operator's capture context, the CSV's fruitlet load and
// range, and exactly the LS, WS, AS that offline perception computes from the same files; a frame
// without a sonar row is rejected by sensor-fusion; the feed ends by itself with exit 0; bad inputs
// exit 2.
#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "datethin/vision/perception.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace db = datethin::bunch;
namespace dv = datethin::vision;

namespace {

constexpr std::uint64_t kLiveBit = 1ULL << 63U;
constexpr std::uint64_t kSequenceMask = (1ULL << 39U) - 1ULL;

// Each test's files live in its own temporary directory.
class LiveFeed : public datethin::test_support::TempDirTest {
 protected:
  [[nodiscard]] std::filesystem::path fresh_dir(const std::string& name) const {
    const auto dir = temp_dir_ / name;
    std::filesystem::create_directories(dir);
    return dir;
  }
};

struct Recorded {
  std::filesystem::path png;
  double range_m{};
  double fruitlet_load{};
};

// Renders `count` bunches at 640x480 (the default camera) into dir/frame_001.png ...; the sonar CSV
// lists the first `with_sonar` of them (frame column, then the range to the true bundling point).
std::vector<Recorded> write_recording(const std::filesystem::path& dir, int count, int with_sonar) {
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(640, 480);
  std::vector<Recorded> frames;
  std::ofstream csv(dir / "sonar.csv");
  csv << "# a live sonar log\nframe,fruitlet_load,range_m,operator_note\n";
  for (int i = 0; i < count; ++i) {
    const auto epoch = static_cast<db::Epoch>(i % 3 + 1);
    const db::Bunch bunch =
        db::generate_bunch(db::Whorl::second, epoch, 900 + static_cast<std::uint64_t>(i));
    const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
    const cv::Mat image =
        db::render_bunch(bunch, pose, camera,
                         {.clutter = true, .clutter_seed = 77U + static_cast<std::uint64_t>(i)});
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03d.png", i + 1);
    Recorded r;
    r.png = dir / name;
    EXPECT_TRUE(cv::imwrite(r.png.string(), image));
    r.range_m =
        (db::bundling_point_base_m(bunch, pose) - camera.base_T_camera.translation()).norm();
    r.fruitlet_load = 1000.0 + 10.0 * i;
    if (i < with_sonar) {
      char line[128];
      std::snprintf(line, sizeof line, "%d,%.1f,%.17g,%s\n", i + 1, r.fruitlet_load, r.range_m,
                    "ok");
      csv << line;
    }
    frames.push_back(r);
  }
  return frames;
}

dv::PerceptionResult offline(const Recorded& r) {
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(640, 480);
  dv::PerceptionInput in;
  in.bgr = cv::imread(r.png.string(), cv::IMREAD_COLOR);
  in.intrinsics = {camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, {}};
  in.base_T_camera = camera.base_T_camera;
  in.range = dv::RangeMeasurement{.range_m = r.range_m,
                                  .sensor_position_base_m = camera.base_T_camera.translation()};
  in.whorl = 2;  // the feed's capture context (--whorl 2 --epoch 3)
  in.epoch = 3;
  return dv::perceive(in);
}

}  // namespace

TEST_F(LiveFeed, PngDirectoryThroughSensorFusionGivesTheOfflinePerception) {
  DomainLease domain;
  const auto dir = fresh_dir("pngs");
  const auto frames = write_recording(dir, 4, 3);  // frame 4 has no sonar reading
  const dds::Participant participant(domain.id());
  Probe<datethin_TaskParameters> parameters(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Process fusion(bin_path("sensor-fusion"), {}, domain.id());
  ASSERT_TRUE(parameters.reader().wait_for_matched(1, 20s)) << fusion.stderr_text();

  Process feed(
      bin_path("datethin-live-feed"),
      {"--images", dir.string(), "--sonar", (dir / "sonar.csv").string(), "--rate", "2", "--whorl",
       "2", "--epoch", "3", "--tree-label", "T-17", "--wait-matched", "1", "--linger", "0.5"},
      domain.id());
  // 2 frames per second: 0.5 s apart, more than sensor-fusion's pairing window (0.2 s), so frame 4
  // cannot take frame 3's reading.
  const auto got = parameters.collect([](const auto& v) { return v.size() >= 3; }, 30000ms);
  ASSERT_EQ(got.size(), 3U) << feed.stderr_text() << fusion.stderr_text();
  for (const auto& p : got) {
    const std::uint64_t sequence = p->task_id & kSequenceMask;
    ASSERT_GE(sequence, 1U);
    ASSERT_LE(sequence, 3U);
    EXPECT_EQ(p->task_id & kLiveBit, kLiveBit) << "a live task id";
    EXPECT_EQ(p->frame_sequence, sequence);
    EXPECT_EQ(p->bunch_id, 0U);
    EXPECT_EQ(p->revision, 1U);
    EXPECT_EQ(dds::get_string(p->camera_id), "live-camera");
    EXPECT_EQ(p->whorl, datethin_WHORL_2);
    EXPECT_EQ(p->epoch, datethin_EPOCH_3);
    const Recorded& r = frames[sequence - 1];
    EXPECT_DOUBLE_EQ(p->fruitlet_load, r.fruitlet_load);
    EXPECT_DOUBLE_EQ(p->range_m, r.range_m);
    EXPECT_NEAR(p->camera_pose.position_m.z, 1.2, 1e-12);
    const dv::PerceptionResult expected = offline(r);
    ASSERT_TRUE(expected.found);
    EXPECT_EQ(p->quality_flags, expected.quality_flags);
    EXPECT_EQ(p->quality_flags, 0U);
    EXPECT_NEAR(p->spikelet_length_cm, expected.spikelet_length_cm, 1e-9) << r.png;
    EXPECT_NEAR(p->spikelet_width_cm, expected.spikelet_width_cm, 1e-9) << r.png;
    EXPECT_NEAR(p->spikelet_angle_deg, expected.spikelet_angle_deg, 1e-9) << r.png;
    EXPECT_NEAR(p->bundling_point_m.x, expected.bundling_point_base_m.x(), 1e-9);
    EXPECT_NEAR(p->bundling_point_m.z, expected.bundling_point_base_m.z(), 1e-9);
  }
  // The fourth frame has no sonar reading within the window: rejected, with its live task id.
  const auto out = outcomes.collect(
      [](const auto& v) {
        return std::any_of(v.begin(), v.end(),
                           [](const auto& o) { return (o->task_id & kSequenceMask) == 4; });
      },
      20000ms);
  const auto rejected = std::find_if(
      out.begin(), out.end(), [](const auto& o) { return (o->task_id & kSequenceMask) == 4; });
  ASSERT_NE(rejected, out.end()) << fusion.stderr_text();
  EXPECT_EQ((*rejected)->status, datethin_STATUS_REJECTED);
  EXPECT_EQ((*rejected)->stage, datethin_STAGE_FUSION);
  EXPECT_THAT(std::string(dds::get_string((*rejected)->reason)),
              testing::HasSubstr("no SonarReading"))
      << dds::get_string((*rejected)->reason);

  const auto st = feed.wait_for_exit(20s);
  ASSERT_TRUE(st.has_value()) << "the feed ends after its last frame";
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 0) << feed.stderr_text();
  EXPECT_THAT(feed.stderr_text(), testing::HasSubstr("frames_published=4"));
}

TEST_F(LiveFeed, BadInputsExitTwoNamingTheProblem) {
  DomainLease domain;
  const auto dir = fresh_dir("bad");
  std::ofstream(dir / "bad.csv") << "frame,range\n1,1.5\n";
  std::ofstream(dir / "nan.csv") << "range_m,fruitlet_load\n1.5,nan\n";
  write_recording(dir, 1, 1);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{}, "--images"},                                              // no source
      {{"--images", dir.string(), "--video", "x.avi"}, "--images"},  // two sources
      {{"--images", (dir / "missing").string()}, "not a directory"},
      {{"--video", (dir / "missing.avi").string()}, "does not exist"},
      {{"--images", dir.string(), "--sonar", (dir / "bad.csv").string()},
       "range_m and fruitlet_load"},
      {{"--images", dir.string(), "--sonar", (dir / "nan.csv").string()}, "nan.csv:2"},
      {{"--images", dir.string(), "--whorl", "4"}, "--whorl"},
      {{"--images", dir.string(), "--encoding", "gif"}, "--encoding"},
  };
  for (const auto& [argv, mentions] : cases) {
    std::string out;
    std::string err;
    const auto st = run_to_end(bin_path("datethin-live-feed"), argv, domain.id(), 20s, &out, &err);
    EXPECT_TRUE(st.exited);
    EXPECT_EQ(st.code, 2) << mentions << ": " << out << err;
    EXPECT_THAT((out + err), testing::HasSubstr(mentions)) << mentions << ": " << out << err;
  }
  std::string out;
  const auto st = run_to_end(bin_path("datethin-live-feed"), {"--help"}, domain.id(), 20s, &out);
  EXPECT_EQ(st.code, 0);
  for (const char* option :
       {"--images", "--video", "--device", "--sonar", "--rate", "--whorl", "--epoch", "--count"}) {
    EXPECT_THAT(out, testing::HasSubstr(option)) << option << " missing from: " << out;
  }
}
