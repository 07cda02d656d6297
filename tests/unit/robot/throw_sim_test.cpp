// The offline throw (common/robot/throw_sim.hpp): planner + follower + release + flight, no DDS.
#include "datethin/robot/throw_sim.hpp"

#include "datethin/motion/typical_trajectory.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace datethin::robot {
namespace {

ThrowSimulator simulator() {
  return ThrowSimulator(motion::TdmpPlanner(
      motion::load_typical_trajectory(std::string(DATETHIN_MOTION_DATA_DIR) + "/throw.csv")));
}

TEST(ThrowSimulation, StraightThrowReleasesAtPeakSpeedAndLandsAhead) {
  const ThrowSimulator sim = simulator();
  EXPECT_LT(
      (sim.kinematics().forward(sim.typical_start_joints()).translation() - sim.typical_start())
          .norm(),
      1e-6);
  const ThrowOutcome o = sim.simulate({0.0, 0.09, 0.6, 5.0}, FlightModel::ballistic);
  ASSERT_TRUE(o.ok) << o.reason;
  EXPECT_EQ(o.arm.status, TaskStatus::done);
  EXPECT_LT(o.arm.movement_error_m, 0.002);
  // A DMP's speed has one peak, in the middle part of the motion.
  EXPECT_GT(o.release_time_s, 1.0);
  EXPECT_LT(o.release_time_s, 4.0);
  EXPECT_NEAR(o.peak_speed_mps, o.release.velocity_mps.norm(), 1e-12);
  // The release is the fastest the tool moved; the ball lands beyond the release point, in the
  // plane.
  EXPECT_GT(o.landing.radius_m, std::hypot(o.release.position_m.x(), o.release.position_m.y()));
  EXPECT_NEAR(o.landing.angle_deg, 0.0, 1e-6);
  EXPECT_NEAR(o.release.position_m.y(), 0.0, 1e-9);
  const std::optional<Landing> check = ballistic_landing(o.release);
  EXPECT_NEAR((check->position_m - o.landing.position_m).norm(), 0.0, 1e-12);
}

TEST(ThrowSimulation, ReleaseIsWherePlannedSpeedPeaks) {
  const ThrowSimulator sim = simulator();
  const ThrowOutcome o = sim.simulate({30.0, 0.12, 0.55, 5.0}, FlightModel::ballistic);
  ASSERT_TRUE(o.ok) << o.reason;
  // Plan the same throw: the follower tracks it closely, so its speed peaks within a few periods of
  // the plan's.
  const motion::TdmpPlanner planner(
      motion::load_typical_trajectory(std::string(DATETHIN_MOTION_DATA_DIR) + "/throw.csv"));
  motion::PlanRequest r;
  r.start_m = sim.typical_start();
  r.goal_m = throw_end_point(30.0, 0.12, 0.55);
  r.tau_s = 5.0;
  r.dt_s = 0.01;
  r.settle_s = 0.3;
  const auto plan = planner.plan(r);
  ASSERT_TRUE(plan.ok());
  const motion::Waypoint& peak =
      plan->trajectory.waypoints[motion::peak_speed_index(plan->trajectory)];
  EXPECT_NEAR(o.release_time_s, peak.time_s, 0.1);
  EXPECT_NEAR(o.peak_speed_mps, peak.velocity_mps.norm(), 0.02 * peak.velocity_mps.norm());
  EXPECT_LT((o.release.position_m - peak.position_m).norm(), 0.02);
}

TEST(ThrowSimulation, MirroredAngleMirrorsTheLanding) {
  const ThrowSimulator sim = simulator();
  const ThrowOutcome left = sim.simulate({35.0, 0.1, 0.62}, FlightModel::adapted);
  const ThrowOutcome right = sim.simulate({-35.0, 0.1, 0.62}, FlightModel::adapted);
  ASSERT_TRUE(left.ok && right.ok) << left.reason << right.reason;
  EXPECT_NEAR(left.landing.radius_m, right.landing.radius_m, 1e-6);
  EXPECT_NEAR(left.landing.angle_deg, -right.landing.angle_deg, 1e-4);
  EXPECT_GT(left.landing.angle_deg, 5.0);
}

TEST(ThrowSimulation, AdaptedLandsShorterAndDeterministically) {
  const ThrowSimulator sim = simulator();
  const ThrowMetaParameters meta{40.0, 0.05, 0.52};
  const ThrowOutcome b = sim.simulate(meta, FlightModel::ballistic);
  const ThrowOutcome a = sim.simulate(meta, FlightModel::adapted);
  ASSERT_TRUE(a.ok && b.ok) << a.reason << " / " << b.reason;
  EXPECT_EQ(a.release.position_m, b.release.position_m);  // same arm motion, different flight
  EXPECT_LT(a.landing.radius_m, b.landing.radius_m);
  const ThrowOutcome again = sim.simulate(meta, FlightModel::adapted);
  EXPECT_EQ(again.landing.position_m, a.landing.position_m);
}

TEST(ThrowSimulation, LargerRadiusLandsFarther) {
  const ThrowSimulator sim = simulator();
  double previous = 0.0;
  for (const double R : {0.5, 0.55, 0.6, 0.65, 0.7}) {
    const ThrowOutcome o = sim.simulate({10.0, 0.09, R}, FlightModel::ballistic);
    ASSERT_TRUE(o.ok) << o.reason;
    EXPECT_GT(o.landing.radius_m, previous) << R;
    previous = o.landing.radius_m;
  }
}

TEST(ThrowSimulation, RefusesWhatThePlannerOrArmRefuses) {
  const ThrowSimulator sim = simulator();
  const ThrowOutcome far = sim.simulate({0.0, 0.1, 2.5}, FlightModel::ballistic);
  EXPECT_FALSE(far.ok);
  EXPECT_THAT(far.reason, testing::HasSubstr("planner")) << far.reason;
  EXPECT_FALSE(sim.simulate({NAN, 0.1, 0.6}, FlightModel::ballistic).ok);
  EXPECT_FALSE(sim.simulate({0.0, 0.1, -0.6}, FlightModel::ballistic).ok);
  JointVector bad = JointVector::Zero();
  bad[4] = -3.0;  // B beyond its limit
  EXPECT_THAT(sim.simulate_from({0.0, 0.1, 0.6}, FlightModel::ballistic, bad).reason,
              testing::HasSubstr("initial joints"));
}

TEST(ThrowSimulation, ChainsFromTheLastThrowsEndLikeTheServices) {
  // tdmp-planner plans a queued throw from the previous task's goal; the arm is still there.
  const ThrowSimulator sim = simulator();
  const ThrowOutcome first = sim.simulate({20.0, 0.1, 0.6}, FlightModel::ballistic);
  ASSERT_TRUE(first.ok) << first.reason;
  const ThrowOutcome second =
      sim.simulate_from({-20.0, 0.08, 0.55}, FlightModel::ballistic, first.final_joints_rad);
  ASSERT_TRUE(second.ok) << second.reason;
  EXPECT_LT((second.start_m - first.end_point_m).norm(), 0.002);
  EXPECT_LT((second.arm.final_tool_position_m - second.end_point_m).norm(), 0.002);
  // From home (0.785, 0, 1.08) the transformed typical throw passes too close to the shoulder:
  // refused.
  const ThrowOutcome home =
      sim.simulate_from({0.0, 0.1, 0.6}, FlightModel::ballistic, JointVector::Zero());
  EXPECT_FALSE(home.ok);
  EXPECT_THAT(home.reason, testing::HasSubstr("workspace")) << home.reason;
}

}  // namespace
}  // namespace datethin::robot
