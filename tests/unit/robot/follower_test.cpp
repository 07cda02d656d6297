#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "datethin/robot/arm_follower.hpp"
#include "datethin/robot/cut_score.hpp"

namespace datethin::robot {
namespace {

motion::Trajectory line_trajectory(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   double duration_s, double dt_s = 0.01) {
  motion::Trajectory t;
  t.dt_s = dt_s;
  t.tau_s = duration_s;
  t.start_m = a;
  t.goal_m = b;
  const int n = static_cast<int>(duration_s / dt_s);
  for (int k = 0; k <= n; ++k) {
    const double u = static_cast<double>(k) / n;
    const double s = 10 * u * u * u - 15 * u * u * u * u + 6 * u * u * u * u * u;
    motion::Waypoint w;
    w.time_s = k * dt_s;
    w.position_m = a + s * (b - a);
    t.waypoints.push_back(w);
  }
  return t;
}

struct Fixture : ::testing::Test {
  Hp6Kinematics kin;
  FollowerConfig cfg;
  Eigen::Vector3d home_tool = kin.forward(kin.home()).translation();
  ArmFollower arm{kin, cfg, kin.home()};
  double now_s = 0.0;

  std::vector<TaskResult> run(int periods) {
    std::vector<TaskResult> out;
    for (int i = 0; i < periods; ++i) {
      now_s += cfg.control_period_s;
      if (auto r = arm.step(now_s)) out.push_back(*r);
    }
    return out;
  }
};

using RobotFollower = Fixture;

TEST_F(RobotFollower, FollowsTrajectoryToGoalWithinLimits) {
  const Eigen::Vector3d goal = home_tool + Eigen::Vector3d(0.1, 0.15, 0.2);
  ASSERT_TRUE(arm.submit({1, 1, line_trajectory(home_tool, goal, 1.5)}));
  std::vector<TaskResult> results;
  const JointVector vmax = kin.config().speed_limit_radps;
  for (int i = 0; i < 1000 && results.empty(); ++i) {
    now_s += cfg.control_period_s;
    if (auto r = arm.step(now_s)) results.push_back(*r);
    const ArmStatus s = arm.status();
    ASSERT_TRUE(kin.config().joint_limits.contains(s.joint_position_rad));
    ASSERT_TRUE((s.joint_velocity_radps.cwiseAbs().array() <= vmax.array() * (1 + 1e-9)).all());
  }
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].status, TaskStatus::done) << results[0].reason;
  EXPECT_LT(results[0].movement_error_m, cfg.goal_tolerance_m);
  EXPECT_LT(results[0].max_tracking_error_m, 0.005);
  EXPECT_EQ(arm.status().mode, ArmMode::idle);
}

TEST_F(RobotFollower, TracksToolOrientationWhenAsked) {
  FollowerConfig c = cfg;
  c.track_orientation = true;
  ArmFollower oriented(kin, c, kin.home());
  // Tool pitched 20 deg away from straight down, held along the whole path.
  const Eigen::Quaterniond tool(Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()) *
                                Eigen::Quaterniond(kin.forward(kin.home()).linear()));
  motion::Trajectory t =
      line_trajectory(home_tool, home_tool + Eigen::Vector3d(0.05, 0.1, 0.1), 1.0);
  for (motion::Waypoint& w : t.waypoints) w.tool_orientation = tool;
  ASSERT_TRUE(oriented.submit({1, 1, t}));
  std::optional<TaskResult> r;
  double now = 0.0;
  for (int i = 0; i < 1000 && !r; ++i) r = oriented.step(now += c.control_period_s);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status, TaskStatus::done) << r->reason;
  const Eigen::Quaterniond got(oriented.status().tool_pose.linear());
  EXPECT_LT(got.angularDistance(tool), 1e-3);
}

TEST_F(RobotFollower, HoldFreezesTheArmAndResumeCompletes) {
  const Eigen::Vector3d goal = home_tool + Eigen::Vector3d(0.0, 0.2, 0.1);
  ASSERT_TRUE(arm.submit({7, 1, line_trajectory(home_tool, goal, 1.0)}));
  run(100);
  arm.hold();
  run(1);  // honoured within one control period
  const JointVector frozen = arm.status().joint_position_rad;
  EXPECT_EQ(arm.status().mode, ArmMode::holding);
  EXPECT_TRUE(run(500).empty());
  EXPECT_TRUE(arm.status().joint_position_rad == frozen);
  EXPECT_TRUE(arm.status().joint_velocity_radps.isZero());
  EXPECT_EQ(arm.status().active_task_id.value_or(0), 7u);
  arm.resume();
  const auto results = run(1000);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].status, TaskStatus::done);
  EXPECT_NEAR(results[0].elapsed_s, 1.0, 0.1);  // the held time is not counted
}

TEST_F(RobotFollower, QueuedTasksRunInOrder) {
  const Eigen::Vector3d a = home_tool + Eigen::Vector3d(0.1, 0.0, 0.0);
  const Eigen::Vector3d b = home_tool + Eigen::Vector3d(0.1, 0.1, 0.1);
  const Eigen::Vector3d c = home_tool + Eigen::Vector3d(0.0, -0.1, 0.05);
  ASSERT_TRUE(arm.submit({30, 1, line_trajectory(home_tool, a, 0.5)}));
  ASSERT_TRUE(arm.submit({10, 1, line_trajectory(a, b, 0.5)}));
  ASSERT_TRUE(arm.submit({20, 1, line_trajectory(b, c, 0.5)}));
  EXPECT_EQ(arm.status().queue_length, 3u);
  run(1);
  EXPECT_EQ(arm.status().queue_length, 2u);
  EXPECT_EQ(arm.status().active_task_id.value_or(0), 30u);
  const auto results = run(2000);
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(results[0].task_id, 30u);
  EXPECT_EQ(results[1].task_id, 10u);
  EXPECT_EQ(results[2].task_id, 20u);
  for (const TaskResult& r : results) EXPECT_EQ(r.status, TaskStatus::done) << r.reason;
}

TEST_F(RobotFollower, RevisionsReplaceAndStaleOnesAreRefused) {
  const Eigen::Vector3d a = home_tool + Eigen::Vector3d(0.1, 0.0, 0.0);
  ASSERT_TRUE(arm.submit({1, 2, line_trajectory(home_tool, a, 0.5)}));
  EXPECT_FALSE(arm.submit({1, 2, line_trajectory(home_tool, a, 0.5)}));
  EXPECT_FALSE(arm.submit({1, 1, line_trajectory(home_tool, a, 0.5)}));
  EXPECT_FALSE(arm.submit({2, 1, motion::Trajectory{}}));  // empty
  run(50);
  const Eigen::Vector3d now_tool = arm.status().tool_pose.translation();
  const Eigen::Vector3d b = home_tool + Eigen::Vector3d(0.05, 0.1, 0.0);
  ASSERT_TRUE(arm.submit({1, 3, line_trajectory(now_tool, b, 0.5)}));
  const auto results = run(1000);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].revision, 3u);
  EXPECT_LT((results[0].final_tool_position_m - b).norm(), cfg.goal_tolerance_m);
}

TEST_F(RobotFollower, EmergencyStopLatches) {
  ASSERT_TRUE(
      arm.submit({1, 1, line_trajectory(home_tool, home_tool + Eigen::Vector3d(0.1, 0, 0), 0.5)}));
  ASSERT_TRUE(
      arm.submit({2, 1, line_trajectory(home_tool, home_tool + Eigen::Vector3d(0.1, 0, 0), 0.5)}));
  run(20);
  const auto r = arm.emergency_stop("operator");
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status, TaskStatus::failed);
  EXPECT_THAT(r->reason, testing::HasSubstr("emergency stop"));
  EXPECT_EQ(arm.status().mode, ArmMode::emergency_stopped);
  EXPECT_EQ(arm.status().queue_length, 0u);
  const JointVector q = arm.status().joint_position_rad;
  EXPECT_FALSE(arm.submit({3, 1, line_trajectory(home_tool, home_tool, 0.1)}));
  arm.resume();  // resume does not clear an e-stop
  run(100);
  EXPECT_TRUE(arm.status().joint_position_rad == q);
  arm.reset_emergency_stop();
  EXPECT_TRUE(
      arm.submit({3, 1, line_trajectory(arm.status().tool_pose.translation(), home_tool, 0.3)}));
  EXPECT_EQ(run(1000).size(), 1u);
}

TEST_F(RobotFollower, HoldsByItselfWhenTheSourceGoesSilent) {
  FollowerConfig c = cfg;
  c.source_timeout_s = 0.1;
  ArmFollower silent_arm(kin, c, kin.home());
  ASSERT_TRUE(silent_arm.submit(
      {1, 1, line_trajectory(home_tool, home_tool + Eigen::Vector3d(0, 0.2, 0), 1.0)}));
  double t = 0.0;
  silent_arm.note_source_alive(t);
  for (int i = 0; i < 20; ++i) silent_arm.step(t += c.control_period_s);
  EXPECT_EQ(silent_arm.status().mode, ArmMode::running);
  for (int i = 0; i < 30; ++i)
    silent_arm.step(t += c.control_period_s);  // 0.2 s since the last sign of life
  EXPECT_EQ(silent_arm.status().mode, ArmMode::holding);
  EXPECT_TRUE(silent_arm.status().source_silent);
  silent_arm.note_source_alive(t);
  silent_arm.step(t += c.control_period_s);
  EXPECT_EQ(silent_arm.status().mode, ArmMode::running);
}

TEST_F(RobotFollower, UnreachableWaypointFailsTheTask) {
  ASSERT_TRUE(arm.submit({5, 1, line_trajectory(home_tool, Eigen::Vector3d(2.5, 0.0, 1.0), 1.0)}));
  const auto results = run(1000);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].status, TaskStatus::failed);
  EXPECT_THAT(results[0].reason, testing::HasSubstr("unreachable"));
  EXPECT_TRUE(kin.config().joint_limits.contains(arm.status().joint_position_rad));
}

TEST_F(RobotFollower, CancelRemovesQueuedAndAbortsActive) {
  ASSERT_TRUE(
      arm.submit({1, 1, line_trajectory(home_tool, home_tool + Eigen::Vector3d(0.1, 0, 0), 0.5)}));
  ASSERT_TRUE(arm.submit({2, 1, line_trajectory(home_tool, home_tool, 0.5)}));
  run(5);
  EXPECT_FALSE(arm.cancel(2, "operator").has_value());
  EXPECT_EQ(arm.status().queue_length, 0u);
  const auto r = arm.cancel(1, "operator");
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status, TaskStatus::cancelled);
  EXPECT_EQ(arm.status().mode, ArmMode::idle);
}

TEST(RobotCutScore, ScoresAgainstTheCutPlane) {
  CutGeometry g;
  g.bundling_point_m = Eigen::Vector3d(1.0, 0.0, 1.5);
  g.cut_direction = Eigen::Vector3d(0.0, 0.0, -2.0);  // hanging down, not normalised on purpose
  g.true_remaining_length_m = 0.30;
  g.target_fruitlets_left = 2;
  g.bottom_cluster_fruitlets_m = {Eigen::Vector3d(1.0, 0.0, 1.40), Eigen::Vector3d(1.0, 0.05, 1.25),
                                  Eigen::Vector3d(1.0, 0.0, 1.15), Eigen::Vector3d(1.0, 0.0, 1.00)};
  const Eigen::Vector3d goal = cut_goal(g.bundling_point_m, g.cut_direction, 0.30);
  EXPECT_LT((goal - Eigen::Vector3d(1.0, 0.0, 1.2)).norm(), 1e-12);
  const CutScore s = score_cut(goal + Eigen::Vector3d(0.003, 0.0, 0.004), goal, g);
  EXPECT_NEAR(s.movement_error_m, 0.005, 1e-12);
  EXPECT_NEAR(s.achieved_length_m, 0.296, 1e-12);
  EXPECT_NEAR(s.length_error_m, -0.004, 1e-12);
  EXPECT_EQ(s.fruitlets_left, 2);
  EXPECT_EQ(s.fruitlet_error, 0);
  const CutScore deep = score_cut(Eigen::Vector3d(1.0, 0.0, 1.1), goal, g);
  EXPECT_EQ(deep.fruitlets_left, 3);
  EXPECT_EQ(deep.fruitlet_error, 1);
  EXPECT_THROW(score_cut(goal, goal, CutGeometry{{}, Eigen::Vector3d::Zero(), 0, {}, 0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace datethin::robot

#include "datethin/motion/tdmp.hpp"

namespace datethin::robot {
namespace {

// The shipped typical trajectories, planned with their own start and goal, are executable by the
// arm.
TEST(RobotShippedTrajectories, ArmFollowsPlannedApproachAndThrow) {
  const Hp6Kinematics kin;
  std::mt19937_64 rng(11);
  for (const char* name : {"thinning_approach.csv", "throw.csv"}) {
    const motion::TdmpPlanner planner(
        motion::load_typical_trajectory(std::string(DATETHIN_MOTION_DATA_DIR) + "/" + name));
    motion::PlanRequest r;
    r.start_m = planner.typical().start();
    r.goal_m = planner.typical().goal();
    r.tau_s = planner.typical().duration_s();
    r.dt_s = 0.01;
    const auto plan = planner.plan(r);
    ASSERT_TRUE(plan.ok()) << plan.refusal().reason();
    const auto start = kin.solve_position(r.start_m, kin.home(), IkOptions{}, &rng);
    ASSERT_TRUE(start.ok()) << name << ": " << start.refusal().reason();
    FollowerConfig cfg;
    ArmFollower arm(kin, cfg, start->joint_position_rad);
    ASSERT_TRUE(arm.submit({1, 1, plan->trajectory}));
    std::optional<TaskResult> result;
    double t = 0.0;
    for (int i = 0; i < 3000 && !result; ++i) result = arm.step(t += cfg.control_period_s);
    ASSERT_TRUE(result.has_value()) << name;
    EXPECT_EQ(result->status, TaskStatus::done) << name << ": " << result->reason;
    EXPECT_LT(result->movement_error_m, cfg.goal_tolerance_m) << name;
    EXPECT_LT(result->max_tracking_error_m, 0.01) << name;
  }
}

}  // namespace
}  // namespace datethin::robot

#include "datethin/motion/cut_approach.hpp"

namespace datethin::robot {
namespace {

// The planner's thinning motion for a bunch where the main job hangs them (1.1 m in front of the
// base): the arm cuts at the cut time, on the cut point, then retreats to the pre-cut point.
TEST(RobotShippedTrajectories, ArmCutsAtTheCutTimeAndEndsOnTheRetreatPoint) {
  const Hp6Kinematics kin;
  const motion::TdmpPlanner planner(motion::load_typical_trajectory(
      std::string(DATETHIN_MOTION_DATA_DIR) + "/thinning_approach.csv"));
  motion::CutRequest r;
  r.start_m = kin.forward(kin.home()).translation();
  const Eigen::Vector3d bundling(1.1, 0.0, 1.45), d = Eigen::Vector3d(0.0, 0.3, -1.0).normalized();
  r.cut_point_m = bundling + 0.3 * d;
  r.cut_direction = d;
  const auto plan =
      motion::plan_cut(planner, r, motion::CutStroke{}, motion::Workspace{}, std::nullopt);
  ASSERT_TRUE(plan.ok()) << plan.refusal().reason();
  const double cut_time_s = plan->trajectory.waypoints[motion::cut_index(plan->trajectory)].time_s;
  EXPECT_NEAR(cut_time_s, plan->cut_time_s, 1e-9);

  FollowerConfig cfg;
  cfg.control_period_s = 0.01;  // arm-sim's 100 Hz
  ArmFollower arm(kin, cfg, kin.home());
  ASSERT_TRUE(arm.submit({1, 1, plan->trajectory, cut_time_s}));
  std::optional<TaskResult> result;
  double t = 0.0;
  for (int i = 0; i < 1000 && !result; ++i) result = arm.step(t += cfg.control_period_s);
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->status, TaskStatus::done) << result->reason;
  EXPECT_TRUE(result->cut_reached);
  EXPECT_EQ(result->goal_m, r.cut_point_m);
  EXPECT_LT((result->cut_tool_position_m - r.cut_point_m).norm(), cfg.goal_tolerance_m);
  EXPECT_LT(result->movement_error_m, cfg.goal_tolerance_m);
  // The task ended at the retreat point, not on the cut point.
  EXPECT_LT((result->final_tool_position_m - plan->pre_cut_m).norm(), cfg.goal_tolerance_m);
  EXPECT_GT((result->final_tool_position_m - r.cut_point_m).norm(), 0.1);

  // Cancelled on the way in: no cut happened, the result says so.
  ASSERT_TRUE(arm.submit({2, 1, plan->trajectory, cut_time_s}));
  for (int i = 0; i < 50; ++i) (void)arm.step(t += cfg.control_period_s);
  const auto cancelled = arm.cancel(2, "operator");
  ASSERT_TRUE(cancelled.has_value());
  EXPECT_FALSE(cancelled->cut_reached);
  EXPECT_EQ(cancelled->cut_tool_position_m, cancelled->final_tool_position_m);
}

}  // namespace
}  // namespace datethin::robot
