// Bad TaskCancel samples: refused with a reason that names the problem, counted, and the next good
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

TEST(BadInput, TaskCancel) {
  LoneArm a;
  dds::Writer<datethin_TaskCancel> cancels(a.participant);
  ASSERT_TRUE(a.matched(a.trajectories)) << a.arm.stderr_text();
  ASSERT_TRUE(a.matched(cancels));
  ASSERT_TRUE(a.outcomes.reader().wait_for_matched(1, 20s));
  const auto cancel = [&](std::uint64_t id) {
    datethin_TaskCancel c{};
    c.task_id = id;
    dds::set_string(c.reason, "operator");
    cancels.write(c);
  };

  std::size_t refusals = 0;
  cancel(0);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(a.arm, "TaskCancel", refusals, "task_id 0 is reserved"));

  // A cancel before the task's trajectory: the trajectory ends it as cancelled on arrival.
  cancel(5);
  ASSERT_TRUE(wait_status(a.status, "arm-sim", [](const auto& s) {
    return counter(s, "cancel.before_trajectory") == 1;
  }));
  {
    TrajectorySample early(5, kGoalA);
    a.trajectories.write(early.t);
  }
  auto o = a.outcome_of(5);
  ASSERT_TRUE(o.has_value()) << a.arm.stderr_text();
  EXPECT_EQ((*o)->status, datethin_STATUS_CANCELLED);

  // A running task cancelled, and a repeated cancel: tests/unit/arm_sim_node/arm_logic_test.cpp.
  ASSERT_NO_FATAL_FAILURE(expect_status_and_clean_stop(a.arm, a.status, "arm-sim", 1, "task_id 0",
                                                       {{"cancel.before_trajectory", 1}}));
}
