// Bad Trajectory samples: refused with a reason that names the problem, counted, and the next good
// sample gives the normal output (kit/bad_input.hpp).
#include "bad_input.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "lone_arm.hpp"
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

TEST(BadInput, Trajectory) {
  LoneArm a;
  ASSERT_TRUE(a.matched(a.trajectories)) << a.arm.stderr_text();
  ASSERT_TRUE(a.outcomes.reader().wait_for_matched(1, 20s));

  using Case = BadCase<datethin_Trajectory>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown kind", "unknown task kind 9", [](auto& t) { set_raw(t.kind, 9); }},
      {"unknown flight model", "flight_model 9 is not a FlightModel",
       [](auto& t) { set_raw(t.flight_model, 9); }},
  };
  std::vector<Case> cases{
      {"task id 0", "task_id 0 is reserved", [](auto& t) { t.task_id = 0; }},
      {"zero dt", "dt_s = 0 must be positive", [](auto& t) { t.dt_s = 0; }},
      {"no waypoints", "no waypoints", [](auto& t) { t.waypoints._length = 0; }},
      {"waypoint times not increasing", "waypoint times not increasing at index 3",
       [](auto& t) { t.waypoints._buffer[3].t_s = t.waypoints._buffer[2].t_s; }},
      {"first waypoint before 0", "first waypoint before t = 0",
       [](auto& t) { t.waypoints._buffer[0].t_s = -0.5; }},
      {"a waypoint beyond the reach", "waypoint 5: ",
       [](auto& t) {
         t.waypoints._buffer[5].position_m = {5.0, 0.0, 1.0};
       }},
      {"goal outside the workspace", "goal outside the workspace",
       [](auto& t) {
         t.goal_m = {3.0, 0.0, 1.0};
       }},
      {"tool orientation zero", "waypoints[4].tool_orientation is not a unit quaternion",
       [](auto& t) {
         t.waypoints._buffer[4].tool_orientation = {0.0, 0.0, 0.0, 0.0};
       }},
      {"oversized: motion of 3 hours", "longer than max_trajectory_s",
       [](auto& t) { t.waypoints._buffer[t.waypoints._length - 1].t_s = 1e4; }},
  };
  {
    TrajectorySample base(1, kGoalA);
    auto numeric = non_finite_cases(base.t);
    cases.insert(cases.end(), numeric.begin(), numeric.end());
  }
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_Trajectory>(
      a.arm, "Trajectory", cases,
      [&](const Case& c) {
        TrajectorySample s(++next_id, kGoalA);
        c.spoil(s.t);
        a.trajectories.write(s.t);
      },
      unsendable);

  // The next good trajectory runs to its end.
  {
    TrajectorySample good(7, kGoalA);
    a.trajectories.write(good.t);
  }
  const auto done = a.outcome_of(7);
  ASSERT_TRUE(done.has_value()) << a.arm.stderr_text();
  EXPECT_EQ((*done)->status, datethin_STATUS_DONE) << dds::get_string((*done)->reason);
  EXPECT_LT((*done)->movement_error_m, 0.005);

  // Stale and duplicate revisions: tests/unit/arm_sim_node/arm_logic_test.cpp.
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(a.arm, a.status, "arm-sim", sent, "non-finite value in"));
}
