// Bad SonarReading samples: refused with a reason that names the problem, counted, and the next
// good sample gives the normal output (kit/bad_input.hpp).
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

TEST(BadInput, SonarReading) {
  FusionUnderTest rig;
  ASSERT_NO_FATAL_FAILURE(rig.wait_until_matched());
  auto [frames, sonars, parameters, status, fusion] = rig.endpoints();  // references into rig

  const Scene scene(12);
  using Case = BadCase<datethin_SonarReading>;
  std::vector<Case> cases{
      {"zero range", "range_m = 0 must be positive", [](auto& r) { r.range_m = 0.0; }},
      {"negative range", "range_m = -1 must be positive", [](auto& r) { r.range_m = -1.0; }},
      {"range beyond the sonar", "range_m = 100 is outside [0, 50]",
       [](auto& r) { r.range_m = 100.0; }},
      {"negative fruitlet load", "fruitlet_load_estimate = -1 is outside",
       [](auto& r) { r.fruitlet_load_estimate = -1.0; }},
      {"impossible fruitlet load", "fruitlet_load_estimate = 1e+07 is outside",
       [](auto& r) { r.fruitlet_load_estimate = 1e7; }},
      {"error fraction above 1", "fruitlet_load_error_fraction = 2 is outside [0, 1]",
       [](auto& r) { r.fruitlet_load_error_fraction = 2.0; }},
      {"sensor 100 m from the robot", "sensor_pose.position_m distance from the base",
       [](auto& r) {
         r.sensor_pose.position_m = {100.0, 0.0, 1.2};
       }},
      {"sensor orientation not a unit quaternion",
       "sensor_pose.orientation is not a unit quaternion",
       [](auto& r) {
         r.sensor_pose.orientation = {0.0, 0.0, 0.0, 0.0};
       }},
  };
  {
    dds::Owned<datethin_SonarReading> sample;
    fill_sonar(*sample, scene, 1, 1);
    auto numeric = non_finite_cases(*sample);
    cases.insert(cases.end(), numeric.begin(), numeric.end());
  }
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_SonarReading>(
      fusion, "SonarReading", cases, [&, &sonars = sonars](const Case& c) {
        dds::Owned<datethin_SonarReading> r;
        fill_sonar(*r, scene, ++next_id, runtime::wall_now_ns());
        dds::set_string(r->sensor_id, "sonar-" + std::to_string(next_id));
        c.spoil(*r);
        sonars.write(*r);
      });

  // A good reading, then the same reading again and an older one: the older ones are ignored,
  // counted.
  const std::int64_t t_ns = runtime::wall_now_ns();
  dds::Owned<datethin_SonarReading> sonar;
  fill_sonar(*sonar, scene, 7, t_ns);
  sonars.write(*sonar);
  std::size_t refusals = rejected_reasons(fusion, "SonarReading").size();
  sonars.write(*sonar);
  ASSERT_NO_FATAL_FAILURE(expect_one_more_rejection(fusion, "SonarReading", refusals,
                                                    "duplicate SonarReading for bunch 7"));
  sonar->header.source_time_ns = t_ns - 1'000'000;
  sonar->range_m = 3.0;  // would move the bundling point if it were taken
  sonars.write(*sonar);
  ASSERT_NO_FATAL_FAILURE(expect_one_more_rejection(fusion, "SonarReading", refusals,
                                                    "stale SonarReading for bunch 7"));

  // The frame pairs with the good reading.
  std::vector<std::uint8_t> bytes = bytes_of(scene.image);
  dds::Owned<datethin_CameraFrame> frame;
  fill_frame(*frame, scene, 7, 1, bytes);
  frames.write(*frame);
  auto got = parameters.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << fusion.stderr_text();
  EXPECT_EQ(got[0]->task_id, 7U);
  EXPECT_DOUBLE_EQ(got[0]->range_m, scene.range_m);
  EXPECT_DOUBLE_EQ(got[0]->fruitlet_load, 4321.0);
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(fusion, status, "sensor-fusion", sent + 2, "stale SonarReading",
                                   {{"duplicate_sonar", 1}, {"stale_sonar", 1}}));
}
