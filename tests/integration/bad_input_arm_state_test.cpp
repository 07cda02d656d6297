// Bad ArmState samples: refused with a reason that names the problem, counted, and the next good
// sample gives the normal output (kit/bad_input.hpp).
#include "bad_input.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "task_samples.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

TEST(BadInput, ArmState) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  dds::Writer<datethin_ArmState> arm(participant);
  Probe<datethin_MetaParameters> meta(participant);
  Probe<datethin_Trajectory> trajectories(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Probe<datethin_ServiceStatus> status(participant);
  Process planner(bin_path("tdmp-planner"), {}, domain.id());
  ASSERT_TRUE(arm.wait_for_matched(1, 20s)) << planner.stderr_text();
  ASSERT_TRUE(meta.writer().wait_for_matched(1, 20s));
  ASSERT_TRUE(outcomes.writer().wait_for_matched(1, 20s));
  ASSERT_TRUE(trajectories.reader().wait_for_matched(1, 20s));

  const auto state = [](const char* arm_id, datethin_Vector3 tool) {
    datethin_ArmState s{};
    dds::set_string(s.arm_id, arm_id);
    s.tool_pose.position_m = tool;
    s.tool_pose.orientation = {1.0, 0.0, 0.0, 0.0};
    s.mode = datethin_ARM_IDLE;
    return s;
  };
  // The planner starts a new task where the arm's tool is (after the refusals below: still there).
  const datethin_Vector3 first_tool{0.80, 0.05, 1.15};
  const auto first = state("arm-1", first_tool);
  // ArmState is best effort: a sample written as the planner's reader is still matching may be
  // lost, so the first state is repeated until the planner has one.
  bool first_taken = false;
  for (int attempt = 0; attempt < 15 && !first_taken; ++attempt) {
    arm.write(first);
    first_taken = wait_status(
                      status, "tdmp-planner", [](const auto& s) { return s.received >= 1; }, 1500ms)
                      .has_value();
  }
  ASSERT_TRUE(first_taken) << planner.stderr_text();

  using Case = BadCase<datethin_ArmState>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown mode", "mode 9 is not an ArmMode", [](auto& s) { set_raw(s.mode, 9); }},
  };
  std::vector<Case> cases{
      {"joint beyond its limit", "joint_position_rad[1] = 10 is outside",
       [](auto& s) { s.joint_position_rad[1] = 10.0; }},
      {"joint speed 100 rad/s", "joint_velocity_rad_s[0] = 100 is outside",
       [](auto& s) { s.joint_velocity_rad_s[0] = 100.0; }},
      {"tool 100 m away", "tool_pose.position_m distance from the base",
       [](auto& s) {
         s.tool_pose.position_m = {100.0, 0.0, 1.0};
       }},
      {"tool beyond the arm's reach", "beyond the reach",
       [](auto& s) {
         s.tool_pose.position_m = {3.0, 0.0, 1.0};
       }},
      {"tool orientation not a unit quaternion", "tool_pose.orientation is not a unit quaternion",
       [](auto& s) {
         s.tool_pose.orientation = {2.0, 0.0, 0.0, 0.0};
       }},
      {"tool speed 100 m/s", "tool_velocity_m_s speed",
       [](auto& s) {
         s.tool_velocity_m_s = {100.0, 0.0, 0.0};
       }},
      {"negative tracking error", "tracking_error_m = -1 is outside",
       [](auto& s) { s.tracking_error_m = -1.0; }},
  };
  auto base = state("arm-x", {0.785, 0.0, 1.08});
  auto numeric = non_finite_cases(base);
  cases.insert(cases.end(), numeric.begin(), numeric.end());
  // Each bad state under its own arm id (ArmState is keep-last 1 per arm: none replaces another
  // unread).
  int next_arm = 100;
  const std::size_t sent = expect_each_rejected<datethin_ArmState>(
      planner, "ArmState", cases,
      [&](const Case& c) {
        auto s = state(("arm-" + std::to_string(++next_arm)).c_str(), {0.785, 0.0, 1.08});
        c.spoil(s);
        arm.write(s);
      },
      unsendable);

  // A task now starts where the good state put the tool: no bad state was taken.
  meta.writer().write(thinning_meta(7, kGoalA));
  auto got = trajectories.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << planner.stderr_text();
  EXPECT_LT(distance(got[0]->waypoints._buffer[0].position_m, first_tool), 1e-9);
  // The task ends; the next good state is followed.
  dds::Owned<datethin_TaskOutcome> done;
  done->task_id = 7;
  done->revision = 1;
  done->status = datethin_STATUS_DONE;
  done->stage = datethin_STAGE_ARM;
  outcomes.writer().write(*done);
  const datethin_Vector3 next_tool{0.78, -0.05, 1.10};
  arm.write(state("arm-1", next_tool));
  // Received: the first state, the bad ones, task 7, its outcome and this state.
  ASSERT_TRUE(wait_status(status, "tdmp-planner", [&](const auto& s) {
    return s.received >= sent + 4;
  })) << planner.stderr_text();
  meta.writer().write(thinning_meta(8, kGoalB));
  got = trajectories.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << planner.stderr_text();
  EXPECT_LT(distance(got[0]->waypoints._buffer[0].position_m, next_tool), 1e-9);
  // Each bad state came from an arm id that then went silent, so the planner's deadline notice
  // ("ArmState deadline missed") may be the last error instead of the last refusal; every
  // refusal's reason was checked in the log above.
  const auto last =
      wait_status(status, "tdmp-planner", [&](const auto& s) { return s.rejected >= sent; });
  ASSERT_TRUE(last.has_value());
  const std::string last_error(dds::get_string((*last)->last_error));
  EXPECT_THAT(last_error, testing::AnyOf(testing::HasSubstr("tracking_error_m"),
                                         testing::HasSubstr("ArmState deadline missed")));
  ASSERT_NO_FATAL_FAILURE(expect_status_and_clean_stop(planner, status, "tdmp-planner", sent, ""));
}
