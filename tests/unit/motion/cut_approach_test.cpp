// The thinning motion (cut_approach.hpp): a TDMP approach to a pre-cut point beside the bunch, the
// stroke in the cut plane into the cut point, the dwell, the retreat back out; and cut_index.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "datethin/motion/cut_approach.hpp"
#include "datethin/motion/offline_plan.hpp"

namespace datethin::motion {
namespace {

const std::string kDataDir = DATETHIN_MOTION_DATA_DIR;
const Eigen::Vector3d kHome(0.785, 0.0, 1.08);  // the HP6's tool at zero joints
const Eigen::Vector3d kShoulder(0.0, 0.0, 0.45);

// A bunch as the main job sees it (scripts/run.sh: 1.1 m in front of the base): it hangs from the
// bundling point along AS in the camera's frontal plane (the y-z plane).
struct Bunch {
  Eigen::Vector3d bundling_m;
  Eigen::Vector3d direction;
  double length_m;
  Eigen::Vector3d cut() const { return bundling_m + length_m * direction; }
  // The planner's default keep-out rule (docs/tdmp-planner.md): rachis and kept strands.
  KeepOut keep_out() const {
    KeepOut k;
    k.volumes.push_back({bundling_m, bundling_m - 0.5 * direction, 0.04, "rachis"});
    k.volumes.push_back(
        {bundling_m, bundling_m + std::max(0.0, length_m - 0.08) * direction, 0.06, "kept bunch"});
    return k;
  }
};

Bunch bunch(double as_deg, double length_m, const Eigen::Vector3d& bundling = {1.1, 0.0, 1.45}) {
  const double a = as_deg * std::numbers::pi / 180.0;
  return {bundling, Eigen::Vector3d(0.0, -std::sin(a), -std::cos(a)), length_m};
}

CutRequest request(const Bunch& b, const Eigen::Vector3d& start) {
  CutRequest r;
  r.start_m = start;
  r.cut_point_m = b.cut();
  r.cut_direction = b.direction;
  r.side_reference_m = kShoulder;
  r.tau_s = 2.0;
  r.dt_s = 0.01;
  r.settle_s = 0.3;
  return r;
}

double clearance(const KeepOut& k, const Eigen::Vector3d& p) {
  double d = 1e9;
  for (const Capsule& c : k.volumes) d = std::min(d, c.distance(p));
  return d;
}

const TdmpPlanner& thinning_planner() {
  static const TdmpPlanner planner(load_typical_trajectory(kDataDir + "/thinning_approach.csv"));
  return planner;
}

TEST(MotionCutApproach, CutSideIsNormalToTheBunchAxisTowardsTheReference) {
  const Eigen::Vector3d cut(1.1, 0.1, 1.2), d = Eigen::Vector3d(0.0, 0.3, -1.0).normalized();
  const Eigen::Vector3d n = cut_side(cut, d, kShoulder);
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  EXPECT_NEAR(n.dot(d), 0.0, 1e-12);
  EXPECT_GT(n.dot(kShoulder - cut), 0.0);
  EXPECT_LT(n.x(), -0.8);  // mostly towards the base, out of the bunch's frontal plane
  // A reference on the axis has no normal component: the horizontal normal d x z instead.
  const Eigen::Vector3d on_axis = cut_side(cut, d, cut - 0.5 * d);
  EXPECT_NEAR(on_axis.norm(), 1.0, 1e-12);
  EXPECT_NEAR(on_axis.dot(d), 0.0, 1e-12);
  EXPECT_NEAR(on_axis.z(), 0.0, 1e-12);
  const Eigen::Vector3d vertical =
      cut_side(cut, Eigen::Vector3d::UnitZ(), cut + Eigen::Vector3d(0, 0, 1));
  EXPECT_NEAR(vertical.norm(), 1.0, 1e-12);
  EXPECT_NEAR(vertical.z(), 0.0, 1e-12);
}

TEST(MotionCutApproach, ShapeIsApproachStrokeDwellRetreatOnOneGrid) {
  const Bunch b = bunch(10.0, 0.3);
  const CutStroke stroke;
  const auto plan =
      plan_cut(thinning_planner(), request(b, kHome), stroke, Workspace{}, b.keep_out());
  ASSERT_TRUE(plan.ok()) << plan.refusal().reason();
  const Trajectory& t = plan->trajectory;
  EXPECT_EQ(t.goal_m, b.cut());
  // Uniform grid: approach tau, stroke, dwell, retreat, settle.
  EXPECT_EQ(t.waypoints.size(),
            static_cast<std::size_t>(std::lround((2.0 + 0.5 + 0.1 + 0.5 + 0.3) / 0.01)) + 1);
  for (std::size_t i = 1; i < t.waypoints.size(); ++i) {
    ASSERT_NEAR(t.waypoints[i].time_s - t.waypoints[i - 1].time_s, 0.01, 1e-9) << i;
  }
  EXPECT_NEAR(plan->approach_end_s, 2.0, 1e-9);
  EXPECT_NEAR(plan->cut_time_s, 2.6, 1e-9);
  // The pre-cut point: offset_m from the cut point, in the cut plane, on the arm's side.
  EXPECT_NEAR((plan->pre_cut_m - b.cut()).norm(), stroke.offset_m, 1e-12);
  EXPECT_NEAR((plan->pre_cut_m - b.cut()).dot(b.direction), 0.0, 1e-12);
  EXPECT_GT((plan->pre_cut_m - b.cut()).dot(kShoulder - b.cut()), 0.0);
  // The TDMP segment ends on the pre-cut point, the trajectory ends at rest there (the retreat).
  const auto at = [&](double time_s) {
    return t.waypoints[static_cast<std::size_t>(std::lround(time_s / 0.01))];
  };
  EXPECT_LT((at(plan->approach_end_s).position_m - plan->pre_cut_m).norm(), 1e-4);
  EXPECT_EQ(t.waypoints.back().position_m, plan->pre_cut_m);
  EXPECT_EQ(t.waypoints.back().velocity_mps, Eigen::Vector3d::Zero());
  // The cut: the dwell sits exactly on the cut point, and cut_index finds its end.
  for (double s = plan->approach_end_s + stroke.stroke_s; s <= plan->cut_time_s + 1e-9; s += 0.01) {
    EXPECT_EQ(at(s).position_m, b.cut()) << s;
  }
  EXPECT_NEAR(t.waypoints[cut_index(t)].time_s, plan->cut_time_s, 1e-9);
  // The stroke and the retreat stay in the cut plane (within the DMP's last sub-millimetre).
  for (const Waypoint& w : t.waypoints) {
    if (w.time_s < plan->approach_end_s) continue;
    EXPECT_LT(std::abs((w.position_m - b.cut()).dot(b.direction)), 1e-4) << w.time_s;
  }
  // Continuous: no step in position or velocity anywhere, the acceleration bounded.
  for (std::size_t i = 1; i < t.waypoints.size(); ++i) {
    const Waypoint &a = t.waypoints[i - 1], &c = t.waypoints[i];
    EXPECT_LT((c.position_m - a.position_m).norm(), 0.02) << i;
    EXPECT_LT((c.velocity_mps - a.velocity_mps).norm(), 0.1) << i;
    // Velocity agrees with the positions (finite difference) on every segment.
    EXPECT_LT(
        ((c.position_m - a.position_m) / 0.01 - 0.5 * (a.velocity_mps + c.velocity_mps)).norm(),
        0.01)
        << i;
  }
}

TEST(MotionCutApproach, ClearsTheKeepOutForTypicalBunchesFromHomeAndFromThePreviousRetreat) {
  // Several AS tilts and lengths; each plan starts at home, and again where the previous bunch's
  // plan ended (consecutive synthetic bunches hang at the same place).
  const std::vector<double> tilts_deg{-40.0, -25.0, -10.0, 0.0, 10.0, 25.0, 40.0};
  const std::vector<double> lengths_m{0.15, 0.25, 0.4, 0.6};
  std::optional<Eigen::Vector3d> previous_end;
  int planned = 0;
  for (const double as : tilts_deg) {
    for (const double length : lengths_m) {
      const Bunch b = bunch(as, length, {1.1, 0.01 * as / 10.0, 1.45});
      SCOPED_TRACE("AS " + std::to_string(as) + " deg, L " + std::to_string(length) + " m");
      const KeepOut k = b.keep_out();
      std::vector<Eigen::Vector3d> starts{kHome};
      if (previous_end) starts.push_back(*previous_end);
      for (const Eigen::Vector3d& start : starts) {
        ASSERT_GT(clearance(k, start), 0.0)
            << "start " << start.transpose() << " inside this bunch";
        const auto plan =
            plan_cut(thinning_planner(), request(b, start), CutStroke{}, Workspace{}, k);
        ASSERT_TRUE(plan.ok()) << plan.refusal().reason() << " from " << start.transpose();
        ++planned;
        const Trajectory& t = plan->trajectory;
        EXPECT_EQ(t.waypoints[cut_index(t)].position_m, b.cut());
        // The retreat leaves the bunch: the end is outside every volume by the offset less the
        // radius.
        EXPECT_GT(clearance(k, t.waypoints.back().position_m), CutStroke{}.offset_m - 0.06 - 1e-9);
        previous_end = t.waypoints.back().position_m;
      }
    }
  }
  EXPECT_GE(planned, 50);
}

TEST(MotionCutApproach, ThePreviousRetreatPointLiesOutsideTheNextBunchAtTheSamePlace) {
  // The chain case that made the old plans fail at waypoint 0: the last cut point lies inside the
  // next bunch's kept strands, the retreat point does not.
  const Bunch first = bunch(5.0, 0.25), next = bunch(15.0, 0.45);
  const auto a = plan_cut(thinning_planner(), request(first, kHome), CutStroke{}, Workspace{},
                          first.keep_out());
  ASSERT_TRUE(a.ok()) << a.refusal().reason();
  EXPECT_LT(clearance(next.keep_out(), first.cut()), 0.0);
  EXPECT_GT(clearance(next.keep_out(), a->trajectory.waypoints.back().position_m), 0.0);
  const auto b =
      plan_cut(thinning_planner(), request(next, a->trajectory.waypoints.back().position_m),
               CutStroke{}, Workspace{}, next.keep_out());
  EXPECT_TRUE(b.ok()) << b.refusal().reason();
}

TEST(MotionCutApproach, APathThatReallyCrossesTheKeptStrandsIsStillRefused) {
  // The tool starts behind the bunch (the tree side): the way to the pre-cut point in front of it
  // goes through the strands that stay.
  const Bunch b = bunch(0.0, 0.4);
  const Eigen::Vector3d behind =
      b.bundling_m + 0.15 * b.direction + Eigen::Vector3d(0.15, 0.0, 0.0);
  const auto plan =
      plan_cut(thinning_planner(), request(b, behind), CutStroke{}, std::nullopt, b.keep_out());
  ASSERT_FALSE(plan.ok());
  EXPECT_THAT(plan.refusal().reason(), testing::HasSubstr("keep-out volume 'kept bunch'"))
      << plan.refusal().reason();
  // And a start inside the kept strands (an old-style chain start at a cut point) is refused at
  // waypoint 0.
  const Bunch next = bunch(15.0, 0.45);
  const auto inside = plan_cut(thinning_planner(), request(next, bunch(5.0, 0.25).cut()),
                               CutStroke{}, Workspace{}, next.keep_out());
  ASSERT_FALSE(inside.ok());
  EXPECT_THAT(inside.refusal().reason(), testing::HasSubstr("'kept bunch' at waypoint 0"))
      << inside.refusal().reason();
}

TEST(MotionCutApproach, RefusesGoalsAndPreCutPointsOutsideTheWorkspaceAndBadStrokes) {
  const Bunch far = bunch(0.0, 0.3, {2.5, 0.0, 1.5});
  const auto out =
      plan_cut(thinning_planner(), request(far, kHome), CutStroke{}, Workspace{}, far.keep_out());
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.refusal().reason(), testing::HasSubstr("goal outside the workspace"))
      << out.refusal().reason();
  // A cut point just inside the reach whose pre-cut point, on the side of a reference beyond it, is
  // not.
  const Bunch edge = bunch(0.0, 0.3, {1.3, 0.0, 1.0});
  CutRequest r = request(edge, kHome);
  r.side_reference_m = edge.cut() + Eigen::Vector3d(1.0, 0.0, 0.0);
  Workspace ws;
  ws.max_radius_m = (edge.cut() - ws.shoulder_m).norm() + 0.01;
  const auto pre = plan_cut(thinning_planner(), r, CutStroke{}, ws, std::nullopt);
  ASSERT_FALSE(pre.ok());
  EXPECT_THAT(pre.refusal().reason(), testing::HasSubstr("pre-cut point outside the workspace"))
      << pre.refusal().reason();
  CutStroke bad;
  bad.stroke_s = 0.0;
  EXPECT_THAT(plan_cut(thinning_planner(), request(edge, kHome), bad, std::nullopt, std::nullopt)
                  .refusal()
                  .reason(),
              testing::HasSubstr("stroke"));
}

TEST(MotionCutApproach, ReplanFromAMovingArmKeepsTheShapeAndEndsOnTheRetreatPoint) {
  const Bunch b = bunch(15.0, 0.3);
  CutRequest r = request(b, Eigen::Vector3d(0.9, 0.05, 1.15));
  r.start_velocity_mps = Eigen::Vector3d(0.1, 0.05, 0.1);
  r.tau_s = 0.8;
  const auto plan = plan_cut(thinning_planner(), r, CutStroke{}, Workspace{}, b.keep_out());
  ASSERT_TRUE(plan.ok()) << plan.refusal().reason();
  const Trajectory& t = plan->trajectory;
  EXPECT_LT((t.waypoints[1].velocity_mps - r.start_velocity_mps).norm(), 0.05);
  EXPECT_EQ(t.waypoints[cut_index(t)].position_m, b.cut());
  EXPECT_EQ(t.waypoints.back().position_m, plan->pre_cut_m);
}

TEST(MotionCutApproach, StrokeReplanGoesStraightFromTheArmToTheMovedCutPoint) {
  // The bunch moved 2 cm while the blade was on its way in: the rest of the stroke goes from the
  // arm's state to the new cut point, then the dwell and the retreat to the new pre-cut point.
  const Bunch moved = bunch(10.0, 0.3, {1.1, 0.02, 1.45});
  const auto first = plan_cut(thinning_planner(), request(bunch(10.0, 0.3), kHome), CutStroke{},
                              Workspace{}, bunch(10.0, 0.3).keep_out());
  ASSERT_TRUE(first.ok()) << first.refusal().reason();
  const Waypoint mid =
      first->trajectory.sample(first->approach_end_s + 0.25);  // half-way into the stroke
  CutRequest r = request(moved, mid.position_m);
  r.start_velocity_mps = mid.velocity_mps;
  r.stroke_only = true;
  r.tau_s = 0.25;
  const auto plan = plan_cut(thinning_planner(), r, CutStroke{}, Workspace{}, moved.keep_out());
  ASSERT_TRUE(plan.ok()) << plan.refusal().reason();
  const Trajectory& t = plan->trajectory;
  EXPECT_EQ(t.waypoints.front().position_m, mid.position_m);
  EXPECT_EQ(t.waypoints.front().velocity_mps, mid.velocity_mps);
  EXPECT_NEAR(plan->approach_end_s, 0.0, 1e-12);
  EXPECT_NEAR(plan->stroke_end_s, 0.25, 1e-9);
  EXPECT_NEAR(plan->cut_time_s, 0.35, 1e-9);
  EXPECT_EQ(t.waypoints[cut_index(t)].position_m, moved.cut());
  EXPECT_EQ(t.waypoints.back().position_m, plan->pre_cut_m);
  EXPECT_EQ(t.waypoints.size(),
            static_cast<std::size_t>(std::lround((0.25 + 0.1 + 0.5 + 0.3) / 0.01)) + 1);
  EXPECT_EQ(plan->dmp.weights().size(), 0);
  // Continuous with the arm's state.
  EXPECT_LT((t.waypoints[1].velocity_mps - mid.velocity_mps).norm(), 0.05);
  CutRequest bad = r;
  bad.tau_s = 0.0;
  EXPECT_FALSE(plan_cut(thinning_planner(), bad, CutStroke{}, Workspace{}, std::nullopt).ok());
}

TEST(MotionTrajectory, CutIndexIsTheLastWaypointClosestToTheGoal) {
  Trajectory t;
  t.goal_m = Eigen::Vector3d(1, 0, 0);
  for (const double x : {0.0, 0.5, 1.0, 1.0, 1.0, 0.8, 0.6}) {
    Waypoint w;
    w.time_s = static_cast<double>(t.waypoints.size()) * 0.1;
    w.position_m = Eigen::Vector3d(x, 0, 0);
    t.waypoints.push_back(w);
  }
  EXPECT_EQ(cut_index(t), 4u);
  // A plain TDMP plan ends on its goal: the cut is its last waypoint.
  PlanRequest p;
  p.start_m = kHome;
  p.goal_m = Eigen::Vector3d(0.95, 0.1, 1.3);
  p.tau_s = 2.0;
  p.dt_s = 0.01;
  p.settle_s = 0.3;
  const auto plain = thinning_planner().plan(p);
  ASSERT_TRUE(plain.ok());
  EXPECT_GT(plain->trajectory.waypoints[cut_index(plain->trajectory)].time_s, 2.0);
  EXPECT_THROW((void)cut_index(Trajectory{}), std::logic_error);
}

}  // namespace
}  // namespace datethin::motion
