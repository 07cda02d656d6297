// arm-sim's policy without DDS (ArmLogic): which Trajectory runs and which is refused, the queue
// bound, cancels before and after a trajectory, the restart quarantine, SafetyStop holds and
// emergency stops, the silent-source hold, truths and the scored outcome.
#include "arm_logic.hpp"

#include "datethin/dds/geometry.hpp"
#include "datethin/dds/sample.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace {

using datethin::dds::borrow;
using datethin::dds::get_string;
using datethin::dds::set_string;
using namespace datethin::armsim;
using testing::Contains;
using testing::HasSubstr;
using testing::IsEmpty;

constexpr std::int64_t kSecond = 1'000'000'000;
constexpr std::int64_t kStartedWallNs = 1'000 * kSecond;

std::string reason_of(const datethin_TaskOutcome& o) {
  return std::string(get_string(o.reason));
}

class ArmLogicTest : public testing::Test {
 protected:
  ArmLogicTest() { settings_.follower.control_period_s = 0.01; }

  ArmLogic& logic() {
    if (!logic_) logic_.emplace(settings_, "arm-a", kStartedWallNs);
    return *logic_;
  }

  // A straight 0.5 s motion from the arm's tool to 5 cm beside it, stamped after the arm started.
  datethin_Trajectory trajectory(std::uint64_t task_id, std::uint32_t revision = 1) {
    const Eigen::Vector3d start = logic().status().tool_pose.translation();
    const Eigen::Vector3d goal = start + Eigen::Vector3d(0.0, 0.05, -0.02);
    auto& points = waypoints_.emplace_back();
    for (int i = 0; i <= 50; ++i) {
      datethin_Waypoint w{};
      w.t_s = 0.01 * i;
      w.position_m = datethin::dds::to_idl(start + (goal - start) * (i / 50.0));
      w.tool_orientation = {1.0, 0.0, 0.0, 0.0};
      points.push_back(w);
    }
    datethin_Trajectory t{};
    t.header.wall_time_ns = kStartedWallNs + kSecond;
    t.task_id = task_id;
    t.revision = revision;
    t.kind = datethin_TASK_THINNING;
    t.bunch_id = task_id;
    t.dt_s = 0.01;
    t.goal_m = datethin::dds::to_idl(goal);
    t.remaining_length_cm = 20.0;
    borrow(t.waypoints, points.data(), points.size());
    return t;
  }

  datethin_SafetyStop safety(const char* source, datethin_SafetyCommand command,
                             std::int64_t wall_time_ns = 0) {
    datethin_SafetyStop s{};
    s.header.wall_time_ns = wall_time_ns;
    set_string(s.source, source);
    set_string(s.reason, "test");
    s.command = command;
    return s;
  }

  datethin_TaskCancel cancel(std::uint64_t task_id) {
    datethin_TaskCancel c{};
    c.task_id = task_id;
    set_string(c.reason, "operator");
    return c;
  }

  datethin_BunchTruth truth(std::uint64_t bunch_id, std::int64_t source_time_ns) {
    datethin_BunchTruth t{};
    t.header.source_time_ns = source_time_ns;
    t.bunch_id = bunch_id;
    t.whorl = datethin_WHORL_1;
    t.epoch = datethin_EPOCH_1;
    t.remaining_length_cm = 20.0;
    t.bundling_point_m = {0.8, 0.0, 1.2};
    t.bunch_pose.orientation = {1.0, 0.0, 0.0, 0.0};
    t.target_fruits_left = 30;
    return t;
  }

  // Runs control steps from `now_ns_` until an outcome is published (at most `max_steps`).
  std::vector<datethin_TaskOutcome> run_until_outcome(int max_steps = 400,
                                                      bool source_matched = true) {
    for (int i = 0; i < max_steps; ++i) {
      ArmEvents e = logic().control_step(now_ns_, source_matched);
      now_ns_ += kSecond / 100;
      if (!e.outcomes.empty()) return e.outcomes;
    }
    return {};
  }

  static std::vector<std::string> rejection_reasons(const ArmEvents& e) {
    std::vector<std::string> reasons;
    for (const datethin::dds::InputRefusal& r : e.rejections) reasons.push_back(r.refusal.reason());
    return reasons;
  }

  ArmSettings settings_;
  std::optional<ArmLogic> logic_;
  std::vector<std::vector<datethin_Waypoint>> waypoints_;
  std::int64_t now_ns_ = 10 * kSecond;
};

TEST_F(ArmLogicTest, AnAcceptedTrajectoryRunsToADoneOutcome) {
  const ArmEvents accepted = logic().on_trajectory(trajectory(7), 0);
  EXPECT_THAT(accepted.outcomes, IsEmpty());
  ASSERT_EQ(accepted.log.size(), 1U);
  EXPECT_THAT(accepted.log[0].text, HasSubstr("\"task accepted\" task_id=7"));
  const auto outcomes = run_until_outcome();
  ASSERT_EQ(outcomes.size(), 1U);
  EXPECT_EQ(outcomes[0].task_id, 7U);
  EXPECT_EQ(outcomes[0].status, datethin_STATUS_DONE);
  EXPECT_EQ(outcomes[0].stage, datethin_STAGE_ARM);
  EXPECT_EQ(get_string(outcomes[0].arm_id), "arm-a");
}

TEST_F(ArmLogicTest, EveryControlStepReportsTheArmState) {
  (void)logic().on_trajectory(trajectory(7), 0);
  const ArmEvents e = logic().control_step(now_ns_, true);
  ASSERT_TRUE(e.arm_state.has_value());
  EXPECT_EQ(e.arm_state->active_task_id, 7U);
  EXPECT_EQ(e.arm_state->active_revision, 1U);
  EXPECT_EQ(e.arm_state->mode, datethin_ARM_MOVING);
}

TEST_F(ArmLogicTest, ATrajectoryForAnotherArmIsCountedAndLeftAlone) {
  datethin_Trajectory t = trajectory(7);
  set_string(t.arm_id, "arm-b");
  const ArmEvents e = logic().on_trajectory(t, 0);
  EXPECT_THAT(e.counters, Contains("trajectory.other_arm"));
  EXPECT_THAT(e.outcomes, IsEmpty());
  EXPECT_THAT(e.rejections, IsEmpty());
}

TEST_F(ArmLogicTest, ADuplicateRevisionIsRefusedAndCounted) {
  (void)logic().on_trajectory(trajectory(7), 0);
  const ArmEvents e = logic().on_trajectory(trajectory(7), 0);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].input, "Trajectory");
  EXPECT_EQ(e.rejections[0].refusal.counter(), "duplicate_revisions");
  EXPECT_THAT(e.outcomes, IsEmpty());
}

TEST_F(ArmLogicTest, AStaleRevisionIsRefusedAndCounted) {
  (void)logic().on_trajectory(trajectory(7, 3), 0);
  const ArmEvents e = logic().on_trajectory(trajectory(7, 2), 0);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].refusal.counter(), "stale_revisions");
}

TEST_F(ArmLogicTest, ATrajectoryOfAnEndedTaskIsRefused) {
  (void)logic().on_trajectory(trajectory(7), 0);
  ASSERT_EQ(run_until_outcome().size(), 1U);
  const ArmEvents e = logic().on_trajectory(trajectory(7, 2), 0);
  EXPECT_THAT(rejection_reasons(e), Contains(HasSubstr("already ended")));
  EXPECT_THAT(e.outcomes, IsEmpty());
}

TEST_F(ArmLogicTest, ABadFirstTrajectoryEndsRejected) {
  datethin_Trajectory t = trajectory(7);
  t.dt_s = 0.0;
  const ArmEvents e = logic().on_trajectory(t, 0);
  EXPECT_THAT(rejection_reasons(e), Contains(HasSubstr("task 7: dt_s")));
  ASSERT_EQ(e.outcomes.size(), 1U);
  EXPECT_EQ(e.outcomes[0].status, datethin_STATUS_REJECTED);
  EXPECT_THAT(reason_of(e.outcomes[0]), HasSubstr("dt_s"));
}

TEST_F(ArmLogicTest, ABadNewerRevisionKeepsTheOldPlan) {
  (void)logic().on_trajectory(trajectory(7), 0);
  datethin_Trajectory t = trajectory(7, 2);
  t.dt_s = 0.0;
  const ArmEvents e = logic().on_trajectory(t, 0);
  EXPECT_EQ(e.rejections.size(), 1U);
  EXPECT_THAT(e.outcomes, IsEmpty());
  const auto outcomes = run_until_outcome();
  ASSERT_EQ(outcomes.size(), 1U);
  EXPECT_EQ(outcomes[0].status, datethin_STATUS_DONE);
  EXPECT_EQ(outcomes[0].revision, 1U);
}

TEST_F(ArmLogicTest, ATrajectoryLongerThanTheLimitIsRefused) {
  settings_.max_trajectory_s = 0.2;
  const ArmEvents e = logic().on_trajectory(trajectory(7), 0);
  ASSERT_EQ(e.outcomes.size(), 1U);
  EXPECT_THAT(reason_of(e.outcomes[0]), HasSubstr("longer than max_trajectory_s"));
}

TEST_F(ArmLogicTest, TheReservedTaskIdIsRefused) {
  const ArmEvents e = logic().on_trajectory(trajectory(0), 0);
  EXPECT_THAT(rejection_reasons(e), Contains(HasSubstr("task_id 0 is reserved")));
}

TEST_F(ArmLogicTest, ATaskBeyondTheQueueBoundEndsRejectedAsArmBusy) {
  settings_.max_queued_tasks = 1;
  ArmEvents last;
  std::uint64_t id = 1;
  for (; id <= 4 && last.outcomes.empty(); ++id) last = logic().on_trajectory(trajectory(id), 0);
  ASSERT_EQ(last.outcomes.size(), 1U);
  EXPECT_EQ(last.outcomes[0].task_id, 2U);
  EXPECT_EQ(last.outcomes[0].status, datethin_STATUS_REJECTED);
  EXPECT_THAT(reason_of(last.outcomes[0]), HasSubstr("arm busy"));
  EXPECT_THAT(last.counters, Contains("rejected.queue_full"));
}

TEST_F(ArmLogicTest, ACancelBeforeTheTrajectoryEndsItCancelledOnArrival) {
  const ArmEvents cancelled = logic().on_cancel(cancel(7));
  EXPECT_THAT(cancelled.counters, Contains("cancel.before_trajectory"));
  const ArmEvents e = logic().on_trajectory(trajectory(7), 0);
  ASSERT_EQ(e.outcomes.size(), 1U);
  EXPECT_EQ(e.outcomes[0].status, datethin_STATUS_CANCELLED);
  EXPECT_THAT(reason_of(e.outcomes[0]), HasSubstr("cancelled before its trajectory arrived"));
}

TEST_F(ArmLogicTest, ACancelOfARunningTaskEndsItCancelled) {
  (void)logic().on_trajectory(trajectory(7), 0);
  (void)logic().control_step(now_ns_, true);
  const ArmEvents e = logic().on_cancel(cancel(7));
  ASSERT_EQ(e.outcomes.size(), 1U);
  EXPECT_EQ(e.outcomes[0].status, datethin_STATUS_CANCELLED);
  EXPECT_EQ(reason_of(e.outcomes[0]), "cancelled: operator");
}

TEST_F(ArmLogicTest, ARepeatedCancelChangesNothing) {
  (void)logic().on_trajectory(trajectory(7), 0);
  (void)logic().on_cancel(cancel(7));
  const ArmEvents e = logic().on_cancel(cancel(7));
  EXPECT_THAT(e.counters, Contains("cancel.duplicate"));
  EXPECT_THAT(e.outcomes, IsEmpty());
}

TEST_F(ArmLogicTest, ACancelOfTheReservedTaskIdIsRefused) {
  const ArmEvents e = logic().on_cancel(cancel(0));
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].input, "TaskCancel");
}

TEST_F(ArmLogicTest, APlanFromBeforeARestartIsQuarantinedThenFails) {
  datethin_Trajectory t = trajectory(7);
  t.header.wall_time_ns = kStartedWallNs - kSecond;
  const ArmEvents e = logic().on_trajectory(t, 5 * kSecond);
  EXPECT_THAT(e.counters, Contains("trajectory.planned_before_restart"));
  EXPECT_THAT(e.outcomes, IsEmpty());
  EXPECT_THAT(logic().end_quarantined(5 * kSecond + kRestartQuarantineNs - 1).outcomes, IsEmpty());
  const ArmEvents ended = logic().end_quarantined(5 * kSecond + kRestartQuarantineNs);
  ASSERT_EQ(ended.outcomes.size(), 1U);
  EXPECT_EQ(ended.outcomes[0].status, datethin_STATUS_FAILED);
  EXPECT_THAT(reason_of(ended.outcomes[0]), HasSubstr("arm restarted mid-task"));
  EXPECT_EQ(logic().quarantined(), 0U);
}

TEST_F(ArmLogicTest, AQuarantinedPlanThePlannerDisposesEndsWithoutAnOutcome) {
  datethin_Trajectory t = trajectory(7);
  t.header.wall_time_ns = kStartedWallNs - kSecond;
  (void)logic().on_trajectory(t, 0);
  EXPECT_THAT(logic().on_trajectory_disposed(7).counters,
              Contains("trajectory.ended_before_restart"));
  EXPECT_THAT(logic().end_quarantined(kRestartQuarantineNs).outcomes, IsEmpty());
}

TEST_F(ArmLogicTest, AHoldStopsTheMotionUntilItsSourceResumes) {
  (void)logic().on_trajectory(trajectory(7), 0);
  (void)logic().on_safety(safety("operator", datethin_SAFETY_HOLD));
  EXPECT_EQ(logic().control_step(now_ns_, true).arm_state->mode, datethin_ARM_HOLDING);
  EXPECT_THAT(run_until_outcome(200), IsEmpty());
  (void)logic().on_safety(safety("operator", datethin_SAFETY_RESUME));
  const auto outcomes = run_until_outcome();
  ASSERT_EQ(outcomes.size(), 1U);
  EXPECT_EQ(outcomes[0].status, datethin_STATUS_DONE);
}

TEST_F(ArmLogicTest, AStaleResumeDoesNotReleaseANewerHold) {
  (void)logic().on_safety(safety("operator", datethin_SAFETY_HOLD, 20 * kSecond));
  const ArmEvents e = logic().on_safety(safety("operator", datethin_SAFETY_RESUME, 10 * kSecond));
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].refusal.counter(), "safety.stale_resume");
  EXPECT_EQ(logic().control_step(now_ns_, true).arm_state->mode, datethin_ARM_HOLDING);
}

TEST_F(ArmLogicTest, ASafetyCommandWithoutASourceIsRefused) {
  const ArmEvents e = logic().on_safety(safety("", datethin_SAFETY_HOLD));
  EXPECT_THAT(rejection_reasons(e), Contains(HasSubstr("source is empty")));
}

TEST_F(ArmLogicTest, AnEmergencyStopCancelsTheRunningAndQueuedTasks) {
  (void)logic().on_trajectory(trajectory(7), 0);
  (void)logic().on_trajectory(trajectory(8), 0);
  (void)logic().control_step(now_ns_, true);
  const ArmEvents e = logic().on_safety(safety("button", datethin_SAFETY_EMERGENCY_STOP));
  ASSERT_EQ(e.outcomes.size(), 2U);
  EXPECT_EQ(e.outcomes[0].task_id, 7U);
  EXPECT_EQ(e.outcomes[1].task_id, 8U);
  for (const auto& o : e.outcomes) EXPECT_EQ(o.status, datethin_STATUS_CANCELLED);
  EXPECT_THAT(e.errors, Contains(HasSubstr("emergency stop: button")));
  EXPECT_EQ(e.service_state, datethin_SERVICE_DEGRADED);
}

TEST_F(ArmLogicTest, ATrajectoryDuringAnEmergencyStopEndsCancelled) {
  (void)logic().on_safety(safety("button", datethin_SAFETY_EMERGENCY_STOP));
  const ArmEvents e = logic().on_trajectory(trajectory(7), 0);
  ASSERT_EQ(e.outcomes.size(), 1U);
  EXPECT_EQ(e.outcomes[0].status, datethin_STATUS_CANCELLED);
  EXPECT_THAT(reason_of(e.outcomes[0]), HasSubstr("emergency stop in force"));
}

TEST_F(ArmLogicTest, TheStoppingSourcesResumeClearsTheEmergencyStop) {
  (void)logic().on_safety(safety("button", datethin_SAFETY_EMERGENCY_STOP));
  const ArmEvents e = logic().on_safety(safety("button", datethin_SAFETY_RESUME));
  EXPECT_EQ(e.service_state, datethin_SERVICE_RUNNING);
  EXPECT_EQ(logic().control_step(now_ns_, true).arm_state->mode, datethin_ARM_IDLE);
}

TEST_F(ArmLogicTest, ASilentTrajectorySourceDegradesTheServiceUntilItIsBack) {
  settings_.follower.source_timeout_s = 0.5;
  (void)logic().control_step(now_ns_, true);
  ArmEvents e;
  for (int i = 0; i < 100 && !e.service_state; ++i) {
    now_ns_ += kSecond / 100;
    e = logic().control_step(now_ns_, false);
  }
  EXPECT_EQ(e.service_state, datethin_SERVICE_DEGRADED);
  EXPECT_THAT(e.errors, Contains(HasSubstr("trajectory source silent")));
  e = logic().control_step(now_ns_ + kSecond / 100, true);
  EXPECT_EQ(e.service_state, datethin_SERVICE_RUNNING);
}

TEST_F(ArmLogicTest, AnOlderTruthOfABunchIsRefusedAsStale) {
  EXPECT_THAT(logic().on_truth(truth(7, 2 * kSecond)).counters, Contains("truth.accepted"));
  const ArmEvents e = logic().on_truth(truth(7, kSecond));
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].refusal.counter(), "truth.stale");
}

TEST_F(ArmLogicTest, TheSameTruthAgainIsRefusedAsADuplicate) {
  (void)logic().on_truth(truth(7, kSecond));
  const ArmEvents e = logic().on_truth(truth(7, kSecond));
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].refusal.counter(), "truth.duplicate");
}

TEST_F(ArmLogicTest, TruthsBeyondTheCapacityForgetTheOldestBunch) {
  for (std::uint64_t id = 1; id <= kTruthCapacity + 1; ++id) (void)logic().on_truth(truth(id, 1));
  EXPECT_EQ(logic().truths(), kTruthCapacity);
  EXPECT_THAT(logic().on_truth(truth(1, 1)).counters, Contains("truth.accepted"));
}

TEST_F(ArmLogicTest, ACutOfABunchWithATruthIsScored) {
  (void)logic().on_truth(truth(7, kSecond));
  (void)logic().on_trajectory(trajectory(7), 0);
  const auto outcomes = run_until_outcome();
  ASSERT_EQ(outcomes.size(), 1U);
  EXPECT_EQ(outcomes[0].true_remaining_length_cm, 20.0);
  EXPECT_EQ(outcomes[0].fruits_target, 30);
  EXPECT_GT(outcomes[0].achieved_remaining_length_cm, 0.0);
}

TEST_F(ArmLogicTest, ACutWithoutATruthIsNotScored) {
  (void)logic().on_trajectory(trajectory(7), 0);
  const auto outcomes = run_until_outcome();
  ASSERT_EQ(outcomes.size(), 1U);
  EXPECT_EQ(outcomes[0].fruits_left, -1);
  EXPECT_EQ(outcomes[0].fruits_target, -1);
}

}  // namespace
