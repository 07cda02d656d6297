// tdmp-planner's policy without DDS (PlannerLogic): the first plan, stale and duplicate revisions,
// the re-plan throttle (interval, goal shift, what is left of tau, the stroke, a cut under way),
// cancels, outcomes and the retirement of a task's Trajectory, the reserved task id, refused
// ArmState, failed plans and failed writes.
#include "planner_policy.hpp"

#include "datethin/dds/geometry.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/task_book.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace dds = datethin::dds;
using datethin::dds::get_string;
using datethin::dds::set_string;
using testing::ElementsAre;
using testing::HasSubstr;
using testing::IsEmpty;
using namespace datethin::planner;

namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSecond = 1'000'000'000;
constexpr std::int64_t kT0 = 1'000 * kSecond;  // the runtime clock when the first plan is made
// Task 1's bunch hangs from (1.1, 0, 1.45); its newer revisions see it moved by 5 cm.
const Eigen::Vector3d kMovedBundlingM(1.1, 0.05, 1.45);

// A thinning task whose bunch hangs straight down from `bundling_m` with L = 30 cm, 1.1 m in front
// of the base, as the main job's bunches do.
datethin_MetaParameters thinning_task(std::uint64_t task_id, std::uint32_t revision,
                                      const Eigen::Vector3d& bundling_m = {1.1, 0.0, 1.45}) {
  constexpr double kLengthCm = 30.0;
  const Eigen::Vector3d goal_m = bundling_m + Eigen::Vector3d(0.0, 0.0, -kLengthCm * 0.01);
  datethin_MetaParameters m{};
  m.task_id = task_id;
  m.revision = revision;
  m.kind = datethin_TASK_THINNING;
  m.bunch_id = 40 + task_id;
  m.remaining_length_cm = kLengthCm;
  m.cut_direction = {0.0, 0.0, -1.0};
  m.goal_m = dds::to_idl(goal_m);
  m.bundling_point_m = dds::to_idl(bundling_m);
  m.capture_time_ns = 77;
  return m;
}

// An ArmState the planner follows: joints at zero, the tool at `tool_m`.
datethin_ArmState arm_state(const Eigen::Vector3d& tool_m, std::uint64_t active_task_id,
                            const Eigen::Vector3d& velocity_mps = Eigen::Vector3d::Zero()) {
  datethin_ArmState s{};
  s.tool_pose.position_m = dds::to_idl(tool_m);
  s.tool_pose.orientation = {1.0, 0.0, 0.0, 0.0};
  s.tool_velocity_m_s = dds::to_idl(velocity_mps);
  s.mode = datethin_ARM_MOVING;
  s.active_task_id = active_task_id;
  return s;
}

datethin_TaskCancel cancel_of(std::uint64_t task_id) {
  datethin_TaskCancel c{};
  c.task_id = task_id;
  return c;
}

datethin_TaskOutcome outcome_of(std::uint64_t task_id) {
  datethin_TaskOutcome o{};
  o.task_id = task_id;
  o.status = datethin_STATUS_DONE;
  return o;
}

class PlannerPolicy : public testing::Test {
 protected:
  static PlannerSettings settings(std::vector<std::string> overrides = {}) {
    const std::string data = DATETHIN_MOTION_DATA_DIR;
    overrides.push_back("typical_thinning=" + data + "/thinning_approach.csv");
    overrides.push_back("typical_throwing=" + data + "/throw.csv");
    return settings_from(config_schema().load("", overrides));
  }

  // Task 1's first plan at kT0; the trajectory it published.
  PlannedTrajectory plan_task_one() {
    PlannerEvents events = logic_.on_meta(thinning_task(1, 1), kT0);
    EXPECT_EQ(events.trajectories.size(), 1U);
    EXPECT_THAT(events.rejections, IsEmpty());
    return events.trajectories.empty() ? PlannedTrajectory{} : events.trajectories.front();
  }

  // Revision `revision` of task 1 with its bunch hanging from `bundling_m`, at `now_ns`.
  PlannerEvents revise_task_one(const Eigen::Vector3d& bundling_m, std::int64_t now_ns,
                                std::uint32_t revision = 2) {
    return logic_.on_meta(thinning_task(1, revision, bundling_m), now_ns);
  }

  // Task 1 planned at kT0 and started by the arm then; its revision 2 `elapsed_s` into it, with
  // the tool (tool_m_) where the first plan has it then.
  PlannerEvents revise_while_active(double elapsed_s,
                                    const Eigen::Vector3d& bundling_m = kMovedBundlingM) {
    const PlannedTrajectory first = plan_task_one();
    tool_m_ = dds::to_eigen(waypoint_at(first, elapsed_s).position_m);
    EXPECT_THAT(logic_.on_arm_state(arm_state(tool_m_, 1), kT0).rejections, IsEmpty());
    return revise_task_one(bundling_m, kT0 + std::llround(elapsed_s * 1e9));
  }

  // The waypoint of `planned` at `time_s` into it.
  static const datethin_Waypoint& waypoint_at(const PlannedTrajectory& planned, double time_s) {
    const auto index = static_cast<std::size_t>(std::lround(time_s / planned.sample.dt_s));
    return planned.waypoints.at(index);
  }

  static std::vector<std::string> reasons(const PlannerEvents& events) {
    std::vector<std::string> out;
    for (const datethin::dds::InputRefusal& r : events.rejections)
      out.push_back(r.input + ": " + r.refusal.reason());
    return out;
  }

  PlannerLogic logic_{settings()};
  Eigen::Vector3d tool_m_ = Eigen::Vector3d::Zero();
};

TEST_F(PlannerPolicy, FirstPlanPublishesATrajectoryFromTheHomePose) {
  const PlannedTrajectory planned = plan_task_one();
  const datethin_Trajectory& t = planned.sample;
  EXPECT_EQ(t.task_id, 1U);
  EXPECT_EQ(t.revision, 1U);
  EXPECT_EQ(t.bunch_id, 41U);
  EXPECT_FALSE(t.replanned);
  EXPECT_EQ(t.start_time_ns, kT0);
  EXPECT_EQ(t.capture_time_ns, 77);
  EXPECT_DOUBLE_EQ(t.dmp.tau_s, 2.0);
  EXPECT_EQ(get_string(t.dmp.formulation), "hoffmann2009");
  EXPECT_GT(t.dmp.basis_count, 0U);
  EXPECT_EQ(planned.dmp_weights.size(), 3U * t.dmp.basis_count);
  ASSERT_FALSE(planned.waypoints.empty());
  // The sequences are the node's to point at the buffers.
  EXPECT_EQ(t.waypoints._length, 0U);
  EXPECT_THAT(planned.counters, IsEmpty());
  EXPECT_THAT(planned.log_line, HasSubstr("\"trajectory\" task_id=1 revision=1 replanned=false"));
  EXPECT_EQ(logic_.tasks_open(), 1U);
}

TEST_F(PlannerPolicy, AStaleRevisionIsRefusedAndCounted) {
  ASSERT_EQ(logic_.on_meta(thinning_task(1, 2), kT0).trajectories.size(), 1U);
  const PlannerEvents events = logic_.on_meta(thinning_task(1, 1), kT0 + kSecond);
  EXPECT_THAT(events.trajectories, IsEmpty());
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_EQ(events.rejections[0].input, "MetaParameters");
  EXPECT_THAT(events.rejections[0].refusal.reason(),
              HasSubstr("stale revision 1 of task 1 (newest 2)"));
  EXPECT_EQ(events.rejections[0].refusal.counter(), "stale_revisions");
  EXPECT_THAT(events.outcomes, IsEmpty());
}

TEST_F(PlannerPolicy, ADuplicateRevisionIsRefusedAndCounted) {
  plan_task_one();
  const PlannerEvents events = logic_.on_meta(thinning_task(1, 1), kT0 + kSecond);
  EXPECT_THAT(events.trajectories, IsEmpty());
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(), HasSubstr("duplicate revision 1 of task 1"));
  EXPECT_EQ(events.rejections[0].refusal.counter(), "duplicate_revisions");
}

TEST_F(PlannerPolicy, ANewerRevisionWithinTheIntervalWaitsAndIsPlannedAtTickAfterIt) {
  plan_task_one();
  const PlannerEvents deferred = revise_task_one(kMovedBundlingM, kT0 + 50 * kMs);
  EXPECT_THAT(deferred.trajectories, IsEmpty());
  EXPECT_THAT(deferred.counters, ElementsAre("replan.deferred"));
  EXPECT_EQ(logic_.replans_pending(), 1U);
  // replan_min_interval_s is 0.2 s: not yet at 0.1 s, due at 0.25 s.
  EXPECT_THAT(logic_.tick(kT0 + 100 * kMs).trajectories, IsEmpty());
  const PlannerEvents due = logic_.tick(kT0 + 250 * kMs);
  ASSERT_EQ(due.trajectories.size(), 1U);
  const PlannedTrajectory& planned = due.trajectories[0];
  EXPECT_EQ(planned.sample.revision, 2U);
  // Still queued on the arm: a fresh plan, not a continuation.
  EXPECT_FALSE(planned.sample.replanned);
  EXPECT_EQ(planned.sample.start_time_ns, kT0 + 250 * kMs);
  EXPECT_THAT(planned.counters, ElementsAre("replan.published"));
  EXPECT_EQ(logic_.replans_pending(), 0U);
}

TEST_F(PlannerPolicy, ANewerRevisionAfterTheIntervalIsPlannedAtOnce) {
  plan_task_one();
  const PlannerEvents events = revise_task_one(kMovedBundlingM, kT0 + kSecond);
  ASSERT_EQ(events.trajectories.size(), 1U);
  EXPECT_EQ(events.trajectories[0].sample.revision, 2U);
  EXPECT_THAT(events.trajectories[0].counters, ElementsAre("replan.published"));
  EXPECT_EQ(logic_.replans_pending(), 0U);
}

TEST_F(PlannerPolicy, AGoalShiftBelowTheMinimumIsNotReplanned) {
  plan_task_one();
  // 5 mm, below replan_min_goal_shift_m (1 cm).
  const PlannerEvents events = revise_task_one({1.1, 0.005, 1.45}, kT0 + kSecond);
  EXPECT_THAT(events.trajectories, IsEmpty());
  EXPECT_THAT(events.rejections, IsEmpty());
  EXPECT_THAT(events.counters, ElementsAre("replan.skipped_small_shift"));
  ASSERT_EQ(events.logs.size(), 1U);
  EXPECT_EQ(events.logs[0].level, LogLine::Level::debug);
  EXPECT_THAT(events.logs[0].text, HasSubstr("goal moved less than the minimum"));
}

TEST_F(PlannerPolicy, TheActiveTaskContinuesFromTheArmOverWhatIsLeftOfTau) {
  const PlannerEvents events = revise_while_active(0.5);
  ASSERT_EQ(events.trajectories.size(), 1U) << testing::PrintToString(reasons(events));
  const datethin_Trajectory& t = events.trajectories[0].sample;
  EXPECT_TRUE(t.replanned);
  EXPECT_NEAR(t.dmp.tau_s, 1.5, 1e-9);
  EXPECT_EQ(dds::to_eigen(t.dmp.start_m), tool_m_);
  EXPECT_THAT(events.trajectories[0].counters, ElementsAre("replan.published"));
}

TEST_F(PlannerPolicy, AReplanNearTheEndOfTheApproachTakesTheMinimumTau) {
  const PlannerEvents events = revise_while_active(1.8);
  ASSERT_EQ(events.trajectories.size(), 1U) << testing::PrintToString(reasons(events));
  // 0.2 s left of tau, below replan_min_tau_s (0.5 s).
  EXPECT_DOUBLE_EQ(events.trajectories[0].sample.dmp.tau_s, 0.5);
}

TEST_F(PlannerPolicy, AReplanInsideTheStrokeIsAStrokeOnly) {
  const PlannerEvents events = revise_while_active(2.1, {1.1, 0.02, 1.45});
  ASSERT_EQ(events.trajectories.size(), 1U) << testing::PrintToString(reasons(events));
  const datethin_Trajectory& t = events.trajectories[0].sample;
  EXPECT_TRUE(t.replanned);
  EXPECT_EQ(get_string(t.dmp.formulation), "none");
  EXPECT_EQ(t.dmp.basis_count, 0U);
  // The stroke ends 2.5 s in (tau 2 s + cut_stroke_s 0.5 s): 0.4 s of it is left.
  EXPECT_NEAR(t.dmp.tau_s, 0.4, 1e-6);
  EXPECT_THAT(events.trajectories[0].counters, ElementsAre("replan.stroke", "replan.published"));
}

TEST_F(PlannerPolicy, AReplanOnceTheCutIsUnderWayIsSkipped) {
  const PlannerEvents events = revise_while_active(2.7);
  EXPECT_THAT(events.trajectories, IsEmpty());
  EXPECT_THAT(events.rejections, IsEmpty());
  EXPECT_THAT(events.counters, ElementsAre("replan.skipped_cut_under_way"));
  ASSERT_EQ(events.logs.size(), 1U);
  EXPECT_THAT(events.logs[0].text, HasSubstr("cut under way"));
}

TEST_F(PlannerPolicy, ACancelEndsTheTaskAndDropsItsPendingReplan) {
  plan_task_one();
  revise_task_one(kMovedBundlingM, kT0 + 50 * kMs);
  ASSERT_EQ(logic_.replans_pending(), 1U);
  const PlannerEvents cancelled = logic_.on_cancel(cancel_of(1));
  EXPECT_THAT(cancelled.rejections, IsEmpty());
  // The arm publishes the CANCELLED outcome of a planned task; the Trajectory is retired then.
  EXPECT_THAT(cancelled.retirements, IsEmpty());
  EXPECT_EQ(logic_.replans_pending(), 0U);
  const PlannerEvents later = logic_.on_meta(thinning_task(1, 3), kT0 + kSecond);
  EXPECT_THAT(later.trajectories, IsEmpty());
  ASSERT_EQ(later.rejections.size(), 1U);
  EXPECT_THAT(later.rejections[0].refusal.reason(), HasSubstr("task 1 already ended"));
  EXPECT_TRUE(later.rejections[0].refusal.counter().empty());
}

TEST_F(PlannerPolicy, TheOutcomeAfterACancelRetiresTheTrajectoryAfterTheDisposeGrace) {
  plan_task_one();
  logic_.on_cancel(cancel_of(1));
  const PlannerEvents events = logic_.on_outcome(outcome_of(1));
  ASSERT_EQ(events.retirements.size(), 1U);
  EXPECT_EQ(events.retirements[0].task_id, 1U);
  EXPECT_EQ(events.retirements[0].grace, std::chrono::seconds(2));
  EXPECT_EQ(logic_.tasks_open(), 0U);
}

TEST_F(PlannerPolicy, ACancelBeforeTheFirstRevisionEndsItAsCancelled) {
  EXPECT_THAT(logic_.on_cancel(cancel_of(5)).rejections, IsEmpty());
  const PlannerEvents events = logic_.on_meta(thinning_task(5, 1), kT0);
  EXPECT_THAT(events.trajectories, IsEmpty());
  EXPECT_THAT(events.rejections, IsEmpty());
  EXPECT_THAT(events.retirements, IsEmpty());
  ASSERT_EQ(events.outcomes.size(), 1U);
  const datethin_TaskOutcome& o = events.outcomes[0];
  EXPECT_EQ(o.task_id, 5U);
  EXPECT_EQ(o.status, datethin_STATUS_CANCELLED);
  EXPECT_EQ(o.stage, datethin_STAGE_PLANNER);
  EXPECT_EQ(get_string(o.reason), "cancelled before planning");
}

TEST_F(PlannerPolicy, AnOutcomeEndsTheTaskAndRetiresItsTrajectory) {
  PlannerLogic logic(settings({"dispose_grace_s=0.5"}));
  ASSERT_EQ(logic.on_meta(thinning_task(1, 1), kT0).trajectories.size(), 1U);
  const PlannerEvents events = logic.on_outcome(outcome_of(1));
  ASSERT_EQ(events.retirements.size(), 1U);
  EXPECT_EQ(events.retirements[0].task_id, 1U);
  EXPECT_EQ(events.retirements[0].grace, std::chrono::milliseconds(500));
  EXPECT_EQ(logic.tasks_open(), 0U);
  const PlannerEvents later = logic.on_meta(thinning_task(1, 2), kT0 + kSecond);
  ASSERT_EQ(later.rejections.size(), 1U);
  EXPECT_THAT(later.rejections[0].refusal.reason(), HasSubstr("task 1 already ended"));
}

TEST_F(PlannerPolicy, AnOutcomeOfATaskWithoutATrajectoryRetiresNothing) {
  EXPECT_THAT(logic_.on_outcome(outcome_of(9)).retirements, IsEmpty());
}

TEST_F(PlannerPolicy, ACancelOfTheReservedTaskIdIsRefused) {
  const PlannerEvents events = logic_.on_cancel(cancel_of(0));
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_EQ(events.rejections[0].input, "TaskCancel");
  EXPECT_THAT(events.rejections[0].refusal.reason(), HasSubstr("task_id 0 is reserved"));
}

TEST_F(PlannerPolicy, MetaParametersOfTheReservedTaskIdAreRejectedWithAnOutcome) {
  const PlannerEvents events = logic_.on_meta(thinning_task(0, 1), kT0);
  EXPECT_THAT(events.trajectories, IsEmpty());
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(), HasSubstr("task 0: task_id 0 is reserved"));
  ASSERT_EQ(events.outcomes.size(), 1U);
  EXPECT_EQ(events.outcomes[0].status, datethin_STATUS_REJECTED);
}

TEST_F(PlannerPolicy, AnArmStateWithANonFiniteToolPositionIsRefused) {
  datethin_ArmState s = arm_state({0.8, 0.0, 1.1}, 0);
  s.tool_pose.position_m.y = std::numeric_limits<double>::quiet_NaN();
  const PlannerEvents events = logic_.on_arm_state(s, kT0);
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_EQ(events.rejections[0].input, "ArmState");
  EXPECT_THAT(events.rejections[0].refusal.reason(),
              HasSubstr("tool_pose.position_m.y is not finite"));
}

TEST_F(PlannerPolicy, AnArmStateWithAJointOutOfRangeIsRefused) {
  datethin_ArmState s = arm_state({0.8, 0.0, 1.1}, 0);
  s.joint_position_rad[2] = 10.0;
  const PlannerEvents events = logic_.on_arm_state(s, kT0);
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(), HasSubstr("joint_position_rad[2]"));
}

TEST_F(PlannerPolicy, AnArmStateBeyondReachIsRefused) {
  const PlannerEvents events = logic_.on_arm_state(arm_state({2.4, 0.0, 0.45}, 0), kT0);
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(), HasSubstr("beyond the reach"));
}

TEST_F(PlannerPolicy, AnotherArmsStateIsIgnoredWhenAnArmIsNamed) {
  PlannerLogic logic(settings({"arm_id=left"}));
  datethin_ArmState s = arm_state({0.8, 0.0, 1.1}, 0);
  set_string(s.arm_id, "right");
  s.tool_pose.position_m.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(logic.on_arm_state(s, kT0).rejections, IsEmpty());
}

TEST_F(PlannerPolicy, APlanThatFailsIsRejectedWithARejectedOutcome) {
  // Out of the arm's reach: the workspace check refuses the plan.
  const PlannerEvents events = logic_.on_meta(thinning_task(1, 1, {2.5, 0.0, 1.45}), kT0);
  EXPECT_THAT(events.trajectories, IsEmpty());
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(), HasSubstr("task 1: "));
  ASSERT_EQ(events.outcomes.size(), 1U);
  const datethin_TaskOutcome& o = events.outcomes[0];
  EXPECT_EQ(o.status, datethin_STATUS_REJECTED);
  EXPECT_EQ(o.stage, datethin_STAGE_PLANNER);
  EXPECT_THAT(events.rejections[0].refusal.reason(), HasSubstr(std::string(get_string(o.reason))));
  EXPECT_EQ(dds::to_eigen(o.goal_m), Eigen::Vector3d(2.5, 0.0, 1.15));
  EXPECT_EQ(o.fruits_left, -1);
  EXPECT_THAT(events.retirements, IsEmpty());
  EXPECT_EQ(logic_.tasks_open(), 0U);
}

TEST_F(PlannerPolicy, ABadFirstRevisionIsRejectedWithARejectedOutcome) {
  datethin_MetaParameters m = thinning_task(1, 1);
  m.cut_direction = {0.0, 0.0, -2.0};
  const PlannerEvents events = logic_.on_meta(m, kT0);
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(),
              HasSubstr("task 1: cut_direction is not a unit vector"));
  ASSERT_EQ(events.outcomes.size(), 1U);
  EXPECT_EQ(events.outcomes[0].status, datethin_STATUS_REJECTED);
}

TEST_F(PlannerPolicy, ABadNewerRevisionKeepsThePlanInForce) {
  plan_task_one();
  datethin_MetaParameters m = thinning_task(1, 2);
  m.cut_direction = {0.0, 0.0, -2.0};
  const PlannerEvents events = logic_.on_meta(m, kT0 + kSecond);
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(),
              HasSubstr("task 1: cut_direction is not a unit vector"));
  EXPECT_THAT(events.outcomes, IsEmpty());
  EXPECT_THAT(events.retirements, IsEmpty());
  EXPECT_EQ(logic_.tasks_open(), 1U);
}

TEST_F(PlannerPolicy, AReplanThatFailsKeepsThePreviousPlan) {
  plan_task_one();
  const PlannerEvents events = revise_task_one({2.5, 0.0, 1.45}, kT0 + kSecond);
  EXPECT_THAT(events.trajectories, IsEmpty());
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(),
              HasSubstr("task 1 revision 2 not re-planned: "));
  EXPECT_THAT(events.outcomes, IsEmpty());
  EXPECT_EQ(logic_.tasks_open(), 1U);
}

TEST_F(PlannerPolicy, AFirstTrajectoryNotWrittenEndsTheTaskAsRejected) {
  plan_task_one();
  const PlannerEvents events = logic_.on_trajectory_not_written(1);
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(), HasSubstr("task 1: trajectory write failed"));
  ASSERT_EQ(events.outcomes.size(), 1U);
  EXPECT_EQ(events.outcomes[0].status, datethin_STATUS_REJECTED);
  // Nothing was written, so there is nothing to retire.
  EXPECT_THAT(events.retirements, IsEmpty());
  EXPECT_EQ(logic_.tasks_open(), 0U);
}

TEST_F(PlannerPolicy, AReplanNotWrittenKeepsThePreviousPlanAndItsThrottle) {
  plan_task_one();
  ASSERT_EQ(revise_task_one(kMovedBundlingM, kT0 + kSecond).trajectories.size(), 1U);
  const PlannerEvents events = logic_.on_trajectory_not_written(1);
  ASSERT_EQ(events.rejections.size(), 1U);
  EXPECT_THAT(events.rejections[0].refusal.reason(),
              HasSubstr("task 1 revision 2 not re-planned: trajectory write failed"));
  EXPECT_THAT(events.outcomes, IsEmpty());
  EXPECT_EQ(logic_.tasks_open(), 1U);
  // The throttle still holds the first plan (kT0): the next revision is not deferred.
  EXPECT_EQ(revise_task_one(kMovedBundlingM, kT0 + kSecond, 3).trajectories.size(), 1U);
}

}  // namespace
