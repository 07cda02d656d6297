// Bad CameraFrame samples: refused with a reason that names the problem, counted, and the next good
// sample gives the normal output (kit/bad_input.hpp).
#include "bad_input.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "fusion_scene.hpp"
#include "fusion_under_test.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "task_samples.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

TEST(BadInput, CameraFrame) {
  FusionUnderTest rig;
  ASSERT_NO_FATAL_FAILURE(rig.wait_until_matched());
  auto [frames, sonars, parameters, status, fusion] = rig.endpoints();  // references into rig

  const Scene scene(11);
  std::vector<std::uint8_t> good = bytes_of(scene.image);
  const auto png = encoded(scene.image, ".png");
  const auto jpeg = encoded(scene.image, ".jpg");
  const auto half_png = std::make_shared<std::vector<std::uint8_t>>(
      png->begin(), png->begin() + static_cast<long>(png->size() / 2));
  const auto half_jpeg = std::make_shared<std::vector<std::uint8_t>>(
      jpeg->begin(), jpeg->begin() + static_cast<long>(jpeg->size() / 2));
  const auto garbage = std::make_shared<std::vector<std::uint8_t>>(4096, 0x5A);
  const auto png_signature_only =
      std::make_shared<std::vector<std::uint8_t>>(std::vector<std::uint8_t>{
          0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13, 'I', 'H', 'D', 'R'});
  const auto truncated =
      std::make_shared<std::vector<std::uint8_t>>(good.begin(), good.end() - 1000);

  using Case = BadCase<datethin_CameraFrame>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown encoding", "unknown encoding 7", [](auto& f) { set_raw(f.encoding, 7); }},
      {"unknown whorl", "context.whorl 9 is not a Whorl",
       [](auto& f) { set_raw(f.context.whorl, 9); }},
      {"unknown epoch", "context.epoch 9 is not an Epoch",
       [](auto& f) { set_raw(f.context.epoch, 9); }},
  };
  std::vector<Case> cases{
      {"png bytes that are not a PNG", "does not start with a png signature",
       [&](auto& f) {
         f.encoding = datethin_ENCODING_PNG;
         use_pixels(f, garbage);
       }},
      {"a PNG signature and nothing else", "png frame does not decode",
       [&](auto& f) {
         f.encoding = datethin_ENCODING_PNG;
         use_pixels(f, png_signature_only);
       }},
      {"a PNG cut in half", "png frame does not decode",
       [&](auto& f) {
         f.encoding = datethin_ENCODING_PNG;
         use_pixels(f, half_png);
       }},
      {"a JPEG cut in half", "jpeg frame is truncated",
       [&](auto& f) {
         f.encoding = datethin_ENCODING_JPEG;
         use_pixels(f, half_jpeg);
       }},
      {"bgr8 bytes 1000 short", "needs 921600 bytes, got 920600",
       [&](auto& f) { use_pixels(f, truncated); }},
      {"height one row less than the bytes", "needs 919680 bytes, got 921600",
       [](auto& f) { f.height_px = 479; }},
      {"bgr8 bytes labelled mono8", "mono8 frame 640x480 needs 307200 bytes",
       [](auto& f) { f.encoding = datethin_ENCODING_MONO8; }},
      {"oversized: wider than max_width_px", "impossible frame size 5000x480",
       [](auto& f) { f.width_px = 5000; }},
      {"zero width", "impossible frame size 0x480", [](auto& f) { f.width_px = 0; }},
      {"focal length below a pixel", "focal length must be > 1 px",
       [](auto& f) { f.intrinsics.fx_px = 0.5; }},
      {"principal point far outside", "principal point", [](auto& f) { f.intrinsics.cx_px = 1e5; }},
      {"camera orientation not a unit quaternion",
       "camera_pose.orientation is not a unit quaternion",
       [](auto& f) {
         f.camera_pose.orientation = {2.0, 0.0, 0.0, 0.0};
       }},
      {"camera 100 m from the robot", "camera_pose.position_m distance from the base",
       [](auto& f) {
         f.camera_pose.position_m = {100.0, 0.0, 1.2};
       }},
  };
  {
    dds::Owned<datethin_CameraFrame> sample;
    fill_frame(*sample, scene, 1, 1, good);
    auto numeric = non_finite_cases(*sample);
    cases.insert(cases.end(), numeric.begin(), numeric.end());
  }
  // Every bad frame is its own bunch and camera: a new instance, so none replaces another unread.
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_CameraFrame>(
      fusion, "CameraFrame", cases,
      [&, &frames = frames](const Case& c) {
        dds::Owned<datethin_CameraFrame> f;
        fill_frame(*f, scene, ++next_id, 1, good);
        dds::set_string(f->camera_id, "cam-" + std::to_string(next_id));
        c.spoil(*f);
        frames.write(*f);
      },
      unsendable);

  // The next good frame (with its sonar reading) gives TaskParameters.
  dds::Owned<datethin_SonarReading> sonar;
  fill_sonar(*sonar, scene, 7, runtime::wall_now_ns());
  sonars.write(*sonar);
  dds::Owned<datethin_CameraFrame> frame;
  fill_frame(*frame, scene, 7, 1, good);
  frames.write(*frame);
  auto got = parameters.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << fusion.stderr_text();
  EXPECT_EQ(got[0]->task_id, 7U);
  EXPECT_EQ(got[0]->revision, 1U);

  // The same frame again, then one captured before it: ignored, counted, no new revision.
  std::size_t refusals = rejected_reasons(fusion, "CameraFrame").size();
  frames.write(*frame);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(fusion, "CameraFrame", refusals, "duplicate frame for task 7"));
  frame->header.source_time_ns -= 1'000'000;
  frames.write(*frame);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(fusion, "CameraFrame", refusals, "stale frame for task 7"));
  EXPECT_TRUE(parameters.collect([](const auto&) { return false; }, 300ms).empty());
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(fusion, status, "sensor-fusion", sent + 2, "stale frame",
                                   {{"duplicate_frames", 1}, {"stale_frames", 1}}));
}
