// tdmp-planner's rules: input checks, the keep-out rule, revisions, where the next plan starts.
#include "planner_logic.hpp"

#include "datethin/motion/offline_plan.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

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
  const auto in = interpret(thinning({0.85, 0.12, 1.35}), {}, {});
  ASSERT_TRUE(in.ok()) << in.refusal().reason();
  EXPECT_DOUBLE_EQ(in->tau_s, 2.0);
  ASSERT_TRUE(in->keep_out.has_value());
  EXPECT_EQ(in->keep_out->volumes.size(), 2u);
  // The tool's z axis points along the cut direction.
  EXPECT_LT((in->tool_orientation * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 0, -1)).norm(),
            1e-9);
}

TEST(PlannerInput, RefusesNonFiniteValuesNamingTheField) {
  auto m = thinning({0.85, 0.12, 1.35});
  m.goal_m.y = std::numeric_limits<double>::quiet_NaN();
  const auto in = interpret(m, {}, {});
  ASSERT_FALSE(in.ok());
  EXPECT_THAT(in.refusal().reason(), testing::HasSubstr("goal_m.y")) << in.refusal().reason();
}

TEST(PlannerInput, RefusesAnUnknownKindTaskZeroAndABadDuration) {
  auto m = thinning({0.85, 0.12, 1.35});
  m.kind = static_cast<datethin_TaskKind>(7);
  EXPECT_THAT(interpret(m, {}, {}).refusal().reason(), testing::HasSubstr("kind"));
  m = thinning({0.85, 0.12, 1.35});
  m.task_id = 0;
  EXPECT_THAT(interpret(m, {}, {}).refusal().reason(), testing::HasSubstr("task_id 0"));
  m = thinning({0.85, 0.12, 1.35});
  m.duration_s = 100.0;
  EXPECT_THAT(interpret(m, {}, {}).refusal().reason(), testing::HasSubstr("duration_s"));
}

TEST(PlannerInput, RefusesAGoalThatDisagreesWithBundlingPointAndLength) {
  auto m = thinning({0.85, 0.12, 1.35});
  m.goal_m.x += 0.05;
  EXPECT_THAT(interpret(m, {}, {}).refusal().reason(), testing::HasSubstr("bundling_point_m + L"));
  m = thinning({0.85, 0.12, 1.35});
  m.cut_direction = {0.0, 0.0, -2.0};
  EXPECT_THAT(interpret(m, {}, {}).refusal().reason(), testing::HasSubstr("unit vector"));
}

TEST(PlannerInput, ThrowingGoalIsCylindricalAboutTheBase) {
  datethin_MetaParameters m{};
  m.task_id = 3;
  m.kind = datethin_TASK_THROWING;
  m.throw_angle_deg = 90.0;
  m.throw_height_m = 0.1;
  m.throw_radius_m = 0.6;
  const auto in = interpret(m, {}, {});
  ASSERT_TRUE(in.ok()) << in.refusal().reason();
  EXPECT_LT((in->goal_m - Eigen::Vector3d(0.0, 0.6, 0.1)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(in->tau_s, 5.0);
  EXPECT_FALSE(in->keep_out.has_value());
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
  const auto v = k.first_violation(through);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->volume, "rachis");
}

namespace {
// A thinning task as sensor-fusion and meta-mapper give it for the main job's bunches (1.1 m in
// front of the base): the bunch hangs from the bundling point along AS in the frontal plane.
datethin_MetaParameters hanging(double as_deg, double length_cm,
                                const Eigen::Vector3d& bundling = {1.1, 0.0, 1.45}) {
  const double a = as_deg * std::numbers::pi / 180.0;
  const Eigen::Vector3d d(0.0, -std::sin(a), -std::cos(a));
  const Eigen::Vector3d goal = bundling + length_cm * 0.01 * d;
  datethin_MetaParameters m = thinning(goal, length_cm);
  m.cut_direction = {d.x(), d.y(), d.z()};
  m.bundling_point_m = {bundling.x(), bundling.y(), bundling.z()};
  return m;
}

const motion::TdmpPlanner& thinning_planner() {
  static const motion::TdmpPlanner planner(motion::load_typical_trajectory(
      std::string(DATETHIN_MOTION_DATA_DIR) + "/thinning_approach.csv"));
  return planner;
}

runtime::Result<motion::CutPlan> plan(const PlanInput& in, const Eigen::Vector3d& start) {
  return plan_thinning(thinning_planner(), in, start, Eigen::Vector3d::Zero(), in.tau_s, 0.01, 0.3,
                       motion::CutStroke{}, motion::Workspace{});
}

const Eigen::Vector3d kHome(0.785, 0.0, 1.08);
}  // namespace

TEST(ThinningMotion, ApproachesFromTheArmSideAndClearsTheDefaultKeepOutForSeveralTilts) {
  // One arm, bunch after bunch at the same place: each plan starts where the previous one ended.
  Eigen::Vector3d start = kHome;
  int planned = 0;
  for (const double as : {-35.0, -20.0, -5.0, 0.0, 10.0, 25.0, 40.0}) {
    for (const double length_cm : {18.0, 30.0, 45.0}) {
      SCOPED_TRACE("AS " + std::to_string(as) + " deg, L " + std::to_string(length_cm) + " cm");
      const auto in = interpret(hanging(as, length_cm), {}, {});
      ASSERT_TRUE(in.ok()) << in.refusal().reason();
      const auto p = plan(*in, start);
      ASSERT_TRUE(p.ok()) << p.refusal().reason();
      ++planned;
      const motion::Trajectory& t = p->trajectory;
      // Ends on the cut point at the cut (arm-sim's cut_index), on the retreat point at the end.
      EXPECT_EQ(t.waypoints[motion::cut_index(t)].position_m, in->goal_m);
      EXPECT_EQ(t.waypoints.back().position_m, p->pre_cut_m);
      // The pre-cut point is on the arm's side: closer to the shoulder than the cut point.
      const Eigen::Vector3d shoulder = motion::Workspace{}.shoulder_m;
      EXPECT_LT((p->pre_cut_m - shoulder).norm(), (in->goal_m - shoulder).norm());
      // The retreat leaves the bunch: the end is outside both volumes.
      for (const auto& v : in->keep_out->volumes)
        EXPECT_GT(v.distance(t.waypoints.back().position_m), 0.0) << v.name;
      start = t.waypoints.back().position_m;
    }
  }
  EXPECT_EQ(planned, 21);
}

TEST(ThinningMotion, TheOldStraightApproachWouldCrossTheKeptStrandsAndIsRefused) {
  // The plain TDMP from the cut point of a bunch at the same place, straight at the cut point:
  // it starts inside the kept strands of the next bunch, so the check refuses it ...
  const auto first = interpret(hanging(5.0, 25.0), {}, {});
  const auto next = interpret(hanging(15.0, 45.0), {}, {});
  ASSERT_TRUE(first.ok() && next.ok());
  motion::PlanRequest straight;
  straight.start_m = first->goal_m;
  straight.goal_m = next->goal_m;
  straight.tau_s = 2.0;
  straight.dt_s = 0.01;
  const auto old =
      motion::plan_and_check(thinning_planner(), straight, motion::Workspace{}, next->keep_out);
  ASSERT_FALSE(old.ok());
  EXPECT_THAT(old.refusal().reason(), testing::HasSubstr("keep-out volume 'kept bunch'"))
      << old.refusal().reason();
  // ... and so is the new motion from there: the check is the same.
  const auto from_cut = plan(*next, first->goal_m);
  ASSERT_FALSE(from_cut.ok());
  EXPECT_THAT(from_cut.refusal().reason(), testing::HasSubstr("keep-out volume 'kept bunch'"))
      << from_cut.refusal().reason();
  // From where the first motion ends (its retreat point) the next one is fine.
  const auto a = plan(*first, kHome);
  ASSERT_TRUE(a.ok()) << a.refusal().reason();
  const auto b = plan(*next, a->trajectory.waypoints.back().position_m);
  EXPECT_TRUE(b.ok()) << b.refusal().reason();
}

TEST(ThinningMotion, APathThroughTheRachisIsStillRefused) {
  // The tool starts behind and above the bundling point (the tree side): its way to the pre-cut
  // point in front of the bunch runs through the rachis.
  const auto in = interpret(hanging(0.0, 30.0), {}, {});
  ASSERT_TRUE(in.ok());
  // (That rachis is beyond the HP6's reach; the workspace is widened so the keep-out decides.)
  motion::Workspace wide;
  wide.max_radius_m = 3.0;
  const auto p = plan_thinning(thinning_planner(), *in, Eigen::Vector3d(1.15, 0.0, 1.75),
                               Eigen::Vector3d::Zero(), 2.0, 0.01, 0.3, motion::CutStroke{}, wide);
  ASSERT_FALSE(p.ok());
  EXPECT_THAT(p.refusal().reason(), testing::HasSubstr("keep-out volume 'rachis'"))
      << p.refusal().reason();
}

TEST(PlanChain, NextTaskStartsWhereTheLastOpenOneEnds) {
  PlanChain c;
  const Eigen::Vector3d home(0.785, 0, 1.08), arm(0.7, 0, 1.0);
  EXPECT_EQ(c.next_start(std::nullopt, home), home);
  EXPECT_EQ(c.next_start(arm, home), arm);
  // A thinning trajectory ends at its retreat point, not on its goal (the cut point).
  c.published({1, 1, arm, {0.85, 0.12, 1.35}, {0.75, 0.12, 1.35}, 2.0, 2.5, 0});
  c.published({2, 1, {0.75, 0.12, 1.35}, {0.8, -0.1, 1.3}, {0.7, -0.1, 1.3}, 2.0, 2.5, 0});
  EXPECT_EQ(c.next_start(arm, home), Eigen::Vector3d(0.7, -0.1, 1.3));
  c.published(
      {1, 2, arm, {0.9, 0.0, 1.3}, {0.8, 0.0, 1.3}, 2.0, 2.5, 0});  // a revision keeps its place
  EXPECT_EQ(c.next_start(arm, home), Eigen::Vector3d(0.7, -0.1, 1.3));
  c.ended(2);
  EXPECT_EQ(c.next_start(arm, home), Eigen::Vector3d(0.8, 0.0, 1.3));
  c.ended(1);
  EXPECT_EQ(c.next_start(arm, home), arm);
}
