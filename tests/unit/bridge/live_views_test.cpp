// What the bridge makes of the contract for Foxglove: frames as JPEG, tasks drawn on their frame,
// the arm's tool path as a scene at a bounded rate. Typed samples in, messages out; no DDS.
#include "live_views.hpp"

#include "datethin/dds/json.hpp"
#include "datethin/dds/sample.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

using namespace datethin;
using namespace datethin::bridge;
using nlohmann::json;

namespace {

class LiveViewsTest : public testing::Test {
 protected:
  LiveViewsTest() : pixels_(16 * 8 * 3, 200) {
    dds::set_string(frame_->camera_id, "cam");
    frame_->frame_sequence = 3;
    frame_->width_px = 16;
    frame_->height_px = 8;
    frame_->encoding = datethin_ENCODING_BGR8;
    frame_->header.wall_time_ns = 123;
    frame_->intrinsics = {10, 10, 8, 4, {}};
    frame_->camera_pose.orientation.w = 1;
    dds::borrow(frame_->pixels, pixels_.data(), pixels_.size());
  }

  // Wanted when the topic is in wanted_; every topic asked about is noted.
  Wanted wanted() {
    return [this](const std::string& topic, const foxglove::Schema& schema) {
      asked_.emplace_back(topic, std::string(schema.name));
      return wanted_.count(topic) != 0;
    };
  }
  datethin_ArmState arm(std::uint64_t task_id, double x) {
    datethin_ArmState s{};
    dds::set_string(s.arm_id, "arm-1");
    s.active_task_id = task_id;
    s.tool_pose.position_m = {x, 0, 1};
    return s;
  }

  std::vector<std::uint8_t> pixels_;
  dds::Owned<datethin_CameraFrame> frame_;
  LiveViews views_;
  std::set<std::string> wanted_;
  std::vector<std::pair<std::string, std::string>> asked_;
};

TEST_F(LiveViewsTest, ARawFrameBecomesAJpegCompressedImage) {
  wanted_ = {"/camera/cam/image/compressed"};
  const auto m = views_.on_frame(*frame_, wanted());
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->topic, "/camera/cam/image/compressed");
  const json image = json::parse(m->json);
  EXPECT_EQ(image["format"], "jpeg");
  EXPECT_EQ(image["source_wall_time_ns"], 123);
  const auto jpeg = dds::base64_decode(image["data"].get<std::string>());
  ASSERT_GE(jpeg.size(), 2u);
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8);
}

TEST_F(LiveViewsTest, AnUnwantedFrameIsNotEncodedButItsTopicIsAnnounced) {
  EXPECT_FALSE(views_.on_frame(*frame_, wanted()).has_value());
  EXPECT_THAT(asked_,
              testing::ElementsAre(std::make_pair(std::string("/camera/cam/image/compressed"),
                                                  std::string("foxglove.CompressedImage"))));
}

TEST_F(LiveViewsTest, PixelsThatDoNotMatchTheFrameSizeAreNotAnImage) {
  wanted_ = {"/camera/cam/image/compressed"};
  frame_->width_px = 17;
  EXPECT_FALSE(views_.on_frame(*frame_, wanted()).has_value());
}

TEST_F(LiveViewsTest, ATaskIsAnnotatedOnTheFrameItCameFrom) {
  wanted_ = {"/camera/cam/annotations"};
  (void)views_.on_frame(*frame_, wanted());
  datethin_TaskParameters t{};
  t.task_id = 1;
  dds::set_string(t.camera_id, "cam");
  t.frame_sequence = 3;
  t.bundling_point_px = {5, 2};
  const auto m = views_.on_task(t, wanted());
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->topic, "/camera/cam/annotations");
  EXPECT_EQ(json::parse(m->json)["circles"].size(), 1u);
  t.frame_sequence = 4;  // a frame the bridge never saw
  EXPECT_FALSE(views_.on_task(t, wanted()).has_value());
}

TEST_F(LiveViewsTest, TheToolPathIsPlanAgainstWhatTheArmReported) {
  wanted_ = {"/arm/arm-1/tool_paths"};
  datethin_Trajectory plan{};
  plan.task_id = 5;
  plan.goal_m = {1, 0, 1};
  std::vector<datethin_Waypoint> waypoints(4);
  for (std::size_t i = 0; i < waypoints.size(); ++i)
    waypoints[i].position_m = {0.1 * static_cast<double>(i), 0, 1};
  dds::borrow(plan.waypoints, waypoints.data(), waypoints.size());
  views_.on_trajectory(plan);
  const auto first = views_.on_arm_state(arm(5, 0.1), 1'000'000'000, wanted());
  ASSERT_TRUE(first.has_value());
  const json scene = json::parse(first->json);
  EXPECT_EQ(scene["entities"][0]["lines"][0]["points"].size(), 4u);
  EXPECT_EQ(scene["entities"][1]["lines"][0]["points"].size(), 1u);
}

TEST_F(LiveViewsTest, ScenesComeAtABoundedRateAndAtOnceForANewTask) {
  wanted_ = {"/arm/arm-1/tool_paths"};
  const std::int64_t t0 = 1'000'000'000;
  EXPECT_TRUE(views_.on_arm_state(arm(5, 0.1), t0, wanted()).has_value());
  EXPECT_FALSE(views_.on_arm_state(arm(5, 0.2), t0 + 10'000'000, wanted()).has_value());
  const auto later = views_.on_arm_state(arm(5, 0.3), t0 + LiveViews::kScenePeriodNs, wanted());
  ASSERT_TRUE(later.has_value());
  EXPECT_EQ(json::parse(later->json)["entities"][1]["lines"][0]["points"].size(), 3u);
  const auto next = views_.on_arm_state(arm(6, 0.9), t0 + LiveViews::kScenePeriodNs + 1, wanted());
  ASSERT_TRUE(next.has_value()) << "a new task shows at once";
  EXPECT_EQ(json::parse(next->json)["entities"][1]["lines"][0]["points"].size(), 1u);
}

TEST_F(LiveViewsTest, PathsKeepAPointOnlyWhereTheToolMovedAFewMillimetres) {
  wanted_ = {"/arm/arm-1/tool_paths"};
  datethin_Trajectory plan{};
  plan.task_id = 5;
  std::vector<datethin_Waypoint> waypoints(34);  // 0.3 mm apart, to 9.9 mm
  for (std::size_t i = 0; i < waypoints.size(); ++i)
    waypoints[i].position_m = {0.0003 * static_cast<double>(i), 0, 1};
  dds::borrow(plan.waypoints, waypoints.data(), waypoints.size());
  views_.on_trajectory(plan);
  for (int i = 0; i < 20; ++i) (void)views_.on_arm_state(arm(5, 0.0003 * i), 1, wanted());
  const auto m = views_.on_arm_state(arm(5, 0.01), 2 * LiveViews::kScenePeriodNs, wanted());
  ASSERT_TRUE(m.has_value());
  const json scene = json::parse(m->json);
  // 0, 2.1, 4.2, 6.3, 8.4 mm and the end, 9.9 mm.
  EXPECT_EQ(scene["entities"][0]["lines"][0]["points"].size(), 6u);
  // 0, 2.1, 4.2 mm, then 10 mm.
  EXPECT_EQ(scene["entities"][1]["lines"][0]["points"].size(), 4u);
}

TEST(LiveTopics, AreCountedByShortNames) {
  EXPECT_EQ(counter_name(image_topic("cam-1")), "image.cam-1");
  EXPECT_EQ(counter_name(annotations_topic("cam-1")), "annotations.cam-1");
  EXPECT_EQ(counter_name(tool_paths_topic("arm-2")), "tool_paths.arm-2");
  EXPECT_EQ(counter_name("CameraFrame"), "CameraFrame");
  EXPECT_EQ(counter_name("/camera//image/compressed"), "/camera//image/compressed");
}

TEST_F(LiveViewsTest, AnIdleArmThatNeverMovedHasNoScene) {
  wanted_ = {"/arm/arm-1/tool_paths"};
  EXPECT_FALSE(views_.on_arm_state(arm(0, 0.0), 1, wanted()).has_value());
}

}  // namespace
