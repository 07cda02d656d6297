// tdmp-planner's rules: input checks, the keep-out rule, revisions, where the next plan starts.
#include "planner_logic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace datethin;
using namespace datethin::planner;

namespace {
datethin_MetaParameters thinning(const Eigen::Vector3d& goal, double length_cm = 15.0) {
  datethin_MetaParameters m{};
  m.task_id = 1;
  m.revision = 1;
  m.kind = datethin_TASK_THINNING;
  m.remaining_length_cm = length_cm;
  m.cut_direction = {0.0, 0.0, -1.0};
  m.goal_m = {goal.x(), goal.y(), goal.z()};
  m.bundling_point_m = {goal.x(), goal.y(), goal.z() + length_cm * 0.01};
  return m;
}
}  // namespace

TEST(PlannerInput, AcceptsAConsistentThinningTaskWithDefaultsAndAKeepOut) {
  const PlanInput in = interpret(thinning({0.85, 0.12, 1.35}), {}, {});
  ASSERT_TRUE(in.ok()) << in.rejection;
  EXPECT_DOUBLE_EQ(in.tau_s, 2.0);
  ASSERT_TRUE(in.keep_out.has_value());
  EXPECT_EQ(in.keep_out->volumes.size(), 2u);
  // The tool's z axis points along the cut direction.
  EXPECT_LT((in.tool_orientation * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 0, -1)).norm(), 1e-9);
}

TEST(PlannerInput, RefusesNonFiniteValuesNamingTheField) {
  auto m = thinning({0.85, 0.12, 1.35});
  m.goal_m.y = std::numeric_limits<double>::quiet_NaN();
  const PlanInput in = interpret(m, {}, {});
  EXPECT_FALSE(in.ok());
  EXPECT_NE(in.rejection.find("goal_m.y"), std::string::npos) << in.rejection;
}

TEST(PlannerInput, RefusesAnUnknownKindTaskZeroAndABadDuration) {
  auto m = thinning({0.85, 0.12, 1.35});
  m.kind = static_cast<datethin_TaskKind>(7);
  EXPECT_NE(interpret(m, {}, {}).rejection.find("kind"), std::string::npos);
  m = thinning({0.85, 0.12, 1.35});
  m.task_id = 0;
  EXPECT_NE(interpret(m, {}, {}).rejection.find("task_id 0"), std::string::npos);
  m = thinning({0.85, 0.12, 1.35});
  m.duration_s = 100.0;
  EXPECT_NE(interpret(m, {}, {}).rejection.find("duration_s"), std::string::npos);
}

TEST(PlannerInput, RefusesAGoalThatDisagreesWithBundlingPointAndLength) {
  auto m = thinning({0.85, 0.12, 1.35});
  m.goal_m.x += 0.05;
  EXPECT_NE(interpret(m, {}, {}).rejection.find("bundling_point_m + L"), std::string::npos);
  m = thinning({0.85, 0.12, 1.35});
  m.cut_direction = {0.0, 0.0, -2.0};
  EXPECT_NE(interpret(m, {}, {}).rejection.find("unit vector"), std::string::npos);
}

TEST(PlannerInput, ThrowingGoalIsCylindricalAboutTheBase) {
  datethin_MetaParameters m{};
  m.task_id = 3;
  m.kind = datethin_TASK_THROWING;
  m.throw_angle_deg = 90.0;
  m.throw_height_m = 0.1;
  m.throw_radius_m = 0.6;
  const PlanInput in = interpret(m, {}, {});
  ASSERT_TRUE(in.ok()) << in.rejection;
  EXPECT_LT((in.goal_m - Eigen::Vector3d(0.0, 0.6, 0.1)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(in.tau_s, 5.0);
  EXPECT_FALSE(in.keep_out.has_value());
}

TEST(KeepOutRule, GuardsRachisAndKeptStrandsButNotTheCutPoint) {
  const Eigen::Vector3d bundling(0.85, 0.12, 1.50), dir(0, 0, -1);
  const KeepOutRule rule;
  const motion::KeepOut k = rule.build(bundling, dir, 0.15);
  const Eigen::Vector3d goal = bundling + 0.15 * dir;
  // Rachis above the bundling point, kept strands below it, the goal outside both.
  EXPECT_LT(k.volumes[0].distance(bundling + Eigen::Vector3d(0, 0, 0.3)), 0.0);
  EXPECT_LT(k.volumes[1].distance(bundling + 0.05 * dir), 0.0);
  for (const auto& v : k.volumes) EXPECT_GT(v.distance(goal), 0.0) << v.name;

  motion::Trajectory through;
  through.goal_m = goal;
  through.waypoints.resize(2);
  through.waypoints[0].position_m = bundling + Eigen::Vector3d(0, 0, 0.2);  // inside the rachis
  through.waypoints[1].position_m = goal;
  const auto v = k.firstViolation(through);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->volume, "rachis");
}

TEST(TaskRevisions, KeepsTheNewestAndRefusesStaleAndEnded) {
  TaskRevisions r(2);
  EXPECT_EQ(r.offer(1, 1), TaskRevisions::Verdict::kNew);
  EXPECT_EQ(r.offer(1, 1), TaskRevisions::Verdict::kStale);
  EXPECT_EQ(r.offer(1, 3), TaskRevisions::Verdict::kNewer);
  EXPECT_EQ(r.offer(1, 2), TaskRevisions::Verdict::kStale);
  EXPECT_EQ(*r.newest(1), 3u);
  r.end(1);
  EXPECT_EQ(r.offer(1, 4), TaskRevisions::Verdict::kEnded);
  // Ended ids are remembered up to the capacity, oldest forgotten first.
  r.end(2);
  r.end(3);
  EXPECT_FALSE(r.ended(1));
  EXPECT_TRUE(r.ended(3));
}

TEST(PlanChain, NextTaskStartsWhereTheLastOpenOneEnds) {
  PlanChain c;
  const Eigen::Vector3d home(0.785, 0, 1.08), arm(0.7, 0, 1.0);
  EXPECT_EQ(c.nextStart(std::nullopt, home), home);
  EXPECT_EQ(c.nextStart(arm, home), arm);
  c.published({1, 1, arm, {0.85, 0.12, 1.35}, 2.0, 0});
  c.published({2, 1, {0.85, 0.12, 1.35}, {0.8, -0.1, 1.3}, 2.0, 0});
  EXPECT_EQ(c.nextStart(arm, home), Eigen::Vector3d(0.8, -0.1, 1.3));
  c.published({1, 2, arm, {0.9, 0.0, 1.3}, 2.0, 0});  // a revision keeps its place
  EXPECT_EQ(c.nextStart(arm, home), Eigen::Vector3d(0.8, -0.1, 1.3));
  c.ended(2);
  EXPECT_EQ(c.nextStart(arm, home), Eigen::Vector3d(0.9, 0.0, 1.3));
  c.ended(1);
  EXPECT_EQ(c.nextStart(arm, home), arm);
}
