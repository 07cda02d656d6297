// Bad TaskParameters samples: refused with a reason that names the problem, counted, and the next
// good sample gives the normal output (kit/bad_input.hpp).
#include "bad_input.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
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

TEST(BadInput, TaskParameters) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_TaskParameters> tasks(participant);
  Probe<datethin_MetaParameters> meta(participant);
  Probe<datethin_ServiceStatus> status(participant);
  // The shipped models: one per whorl x epoch, so only an unknown whorl or epoch has no model.
  Process mapper(bin_path("meta-mapper"), {"--models", source_path("models")}, domain.id());
  ASSERT_TRUE(tasks.writer().wait_for_matched(1, 20s)) << mapper.stderr_text();
  ASSERT_TRUE(meta.reader().wait_for_matched(1, 20s));

  // Inside the shipped 1st whorl / 1st epoch model's training ranges.
  const auto task = [](std::uint64_t id, std::uint32_t revision) {
    auto t = thinning_task(id, revision);
    t->fruitlet_load = 5000;
    t->spikelet_length_cm = 95;
    t->spikelet_width_cm = 38;
    t->spikelet_angle_deg = 3;
    return t;
  };
  using Case = BadCase<datethin_TaskParameters>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown kind", "kind 9 is not a TaskKind", [](auto& t) { set_raw(t.kind, 9); }},
      {"unknown whorl", "whorl 9 is not a Whorl", [](auto& t) { set_raw(t.whorl, 9); }},
      {"unknown epoch", "epoch 7 is not an Epoch", [](auto& t) { set_raw(t.epoch, 7); }},
  };
  std::vector<Case> cases{
      {"task id 0", "task_id 0 is reserved", [](auto& t) { t.task_id = 0; }},
      {"a throw as TaskParameters", "TaskParameters of kind TASK_THROWING",
       [](auto& t) { t.kind = datethin_TASK_THROWING; }},
      {"whorl not given", "whorl/epoch unknown", [](auto& t) { t.whorl = datethin_WHORL_UNKNOWN; }},
      {"negative fruitlet load", "fruitlet_load = -1 is outside",
       [](auto& t) { t.fruitlet_load = -1; }},
      {"impossible fruitlet load", "fruitlet_load = 1e+07 is outside",
       [](auto& t) { t.fruitlet_load = 1e7; }},
      {"zero spikelet length", "spikelet_length_cm = 0 must be positive",
       [](auto& t) { t.spikelet_length_cm = 0; }},
      {"spikelet length 100 m", "spikelet_length_cm = 10000 is outside",
       [](auto& t) { t.spikelet_length_cm = 1e4; }},
      {"negative spikelet width", "spikelet_width_cm = -1 is outside",
       [](auto& t) { t.spikelet_width_cm = -1; }},
      {"spikelet width 100 m", "spikelet_width_cm = 10000 is outside",
       [](auto& t) { t.spikelet_width_cm = 1e4; }},
      {"angle above 90", "spikelet_angle_deg = 90.5 is outside (-90, 90]",
       [](auto& t) { t.spikelet_angle_deg = 90.5; }},
      {"angle -90 (excluded)", "spikelet_angle_deg = -90 is outside (-90, 90]",
       [](auto& t) { t.spikelet_angle_deg = -90; }},
      {"bundling point 1 km away", "bundling_point_m distance from the base",
       [](auto& t) {
         t.bundling_point_m = {1000.0, 0.0, 1.0};
       }},
      {"camera orientation not a unit quaternion",
       "camera_pose.orientation is not a unit quaternion",
       [](auto& t) {
         t.camera_pose.orientation = {2.0, 0.0, 0.0, 0.0};
       }},
      {"zero range", "range_m = 0 must be positive", [](auto& t) { t.range_m = 0; }},
      {"negative first-fruitlet distance", "first_fruitlet_distance_cm = -1 is outside",
       [](auto& t) { t.first_fruitlet_distance_cm = -1; }},
      {"first-fruitlet distance 10 m", "first_fruitlet_distance_cm = 1000 is outside",
       [](auto& t) { t.first_fruitlet_distance_cm = 1000; }},
      {"first-fruitlet distance NaN", "first_fruitlet_distance_cm is not finite",
       [](auto& t) { t.first_fruitlet_distance_cm = std::numeric_limits<double>::quiet_NaN(); }},
      {"unknown quality bit", "quality_flags has unknown bits 0x80",
       [](auto& t) { t.quality_flags = 128; }},
      {"untrusted quality", "QUALITY_NO_SONAR",
       [](auto& t) { t.quality_flags = datethin_QUALITY_NO_SONAR; }},
      {"axis above the horizontal",
       "spikelets' axis points above the horizontal (QUALITY_AXIS_ABOVE_HORIZONTAL)",
       [](auto& t) { t.quality_flags = datethin_QUALITY_AXIS_ABOVE_HORIZONTAL; }},
  };
  auto numeric = non_finite_cases(*task(1, 1));
  cases.insert(cases.end(), numeric.begin(), numeric.end());
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_TaskParameters>(
      mapper, "TaskParameters", cases,
      [&](const Case& c) {
        auto t = task(++next_id, 1);
        c.spoil(*t);
        tasks.writer().write(*t);
      },
      unsendable);

  // The next good task is mapped; then the same revision again and an older one are counted.
  auto good = task(7, 2);
  tasks.writer().write(*good);
  auto got = meta.collect_n(1, 10s);
  ASSERT_EQ(got.size(), 1U) << mapper.stderr_text();
  EXPECT_EQ(got[0]->task_id, 7U);
  EXPECT_GT(got[0]->remaining_length_cm, 0.0);
  std::size_t refusals = rejected_reasons(mapper, "TaskParameters").size();
  tasks.writer().write(*good);
  ASSERT_NO_FATAL_FAILURE(expect_one_more_rejection(mapper, "TaskParameters", refusals,
                                                    "duplicate revision 2 of task 7"));
  auto older = task(7, 1);
  tasks.writer().write(*older);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(mapper, "TaskParameters", refusals, "stale revision 1 of task 7"));
  EXPECT_TRUE(meta.collect([](const auto&) { return false; }, 300ms).empty());
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(mapper, status, "meta-mapper", sent + 2, "stale revision",
                                   {{"duplicate_revisions", 1}, {"stale_revisions", 1}}));
}
