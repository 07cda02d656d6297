// Bad MetaParameters samples: refused with a reason that names the problem, counted, and the next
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

TEST(BadInput, MetaParameters) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_MetaParameters> meta(participant);
  Probe<datethin_Trajectory> trajectories(participant);
  Probe<datethin_ServiceStatus> status(participant);
  Process planner(bin_path("tdmp-planner"), {}, domain.id());
  ASSERT_TRUE(meta.writer().wait_for_matched(1, 20s)) << planner.stderr_text();
  ASSERT_TRUE(trajectories.reader().wait_for_matched(1, 20s));

  const auto throwing = [](datethin_MetaParameters& m) {
    m.kind = datethin_TASK_THROWING;
    m.throw_angle_deg = 18.0;
    m.throw_height_m = 0.6;
    m.throw_radius_m = 0.95;
    m.duration_s = 5.0;
  };
  using Case = BadCase<datethin_MetaParameters>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown kind", "unknown task kind 9", [](auto& m) { set_raw(m.kind, 9); }},
      {"unknown flight model", "flight_model 9 is not a FlightModel",
       [](auto& m) { set_raw(m.flight_model, 9); }},
  };
  std::vector<Case> cases{
      {"task id 0", "task_id 0 is reserved", [](auto& m) { m.task_id = 0; }},
      {"duration 100 s", "duration_s 100.000 s outside", [](auto& m) { m.duration_s = 100; }},
      {"negative duration", "duration_s -1.000 s outside", [](auto& m) { m.duration_s = -1; }},
      {"negative remaining length", "remaining_length_cm -1.00 outside",
       [](auto& m) { m.remaining_length_cm = -1; }},
      {"remaining length 10 m", "remaining_length_cm 1000.00 outside",
       [](auto& m) { m.remaining_length_cm = 1000; }},
      {"cut direction not a unit vector", "cut_direction is not a unit vector",
       [](auto& m) {
         m.cut_direction = {0, 0, -2};
       }},
      {"goal off bundling point + L * direction", "goal_m is 0.1000 m from bundling_point_m",
       [](auto& m) { m.goal_m.x += 0.1; }},
      {"thinning goal outside the workspace", "workspace",
       [](auto& m) {
         m = thinning_meta(m.task_id, {3.0, 0.0, 1.0});
       }},
      {"throw radius 0", "throw_radius_m 0.000 must be > 0",
       [&](auto& m) {
         throwing(m);
         m.throw_radius_m = 0;
       }},
      {"throw end point outside the workspace", "workspace",
       [&](auto& m) {
         throwing(m);
         m.throw_radius_m = 5;
       }},
  };
  auto base = thinning_meta(1, kGoalA);
  auto numeric = non_finite_cases(base);
  cases.insert(cases.end(), numeric.begin(), numeric.end());
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_MetaParameters>(
      planner, "MetaParameters", cases,
      [&](const Case& c) {
        auto m = thinning_meta(++next_id, kGoalA);
        c.spoil(m);
        meta.writer().write(m);
      },
      unsendable);

  auto good = thinning_meta(7, kGoalA);
  good.revision = 2;
  meta.writer().write(good);
  auto got = trajectories.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << planner.stderr_text();
  EXPECT_EQ(got[0]->task_id, 7U);
  EXPECT_GT(got[0]->waypoints._length, 10U);
  std::size_t refusals = rejected_reasons(planner, "MetaParameters").size();
  meta.writer().write(good);
  ASSERT_NO_FATAL_FAILURE(expect_one_more_rejection(planner, "MetaParameters", refusals,
                                                    "duplicate revision 2 of task 7"));
  good.revision = 1;
  meta.writer().write(good);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(planner, "MetaParameters", refusals, "stale revision 1 of task 7"));
  EXPECT_TRUE(trajectories.collect([](const auto&) { return false; }, 300ms).empty());
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(planner, status, "tdmp-planner", sent + 2, "stale revision",
                                   {{"duplicate_revisions", 1}, {"stale_revisions", 1}}));
}
