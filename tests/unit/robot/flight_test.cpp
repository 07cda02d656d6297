// Ball flight models (common/robot/flight.hpp) against closed forms.
#include "datethin/robot/flight.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace datethin::robot {
namespace {

constexpr double kG = 9.81;

TEST(FlightBallistic, HorizontalReleaseFallsForTheFreeFallTime) {
  // 1.226 m high at 1 m/s along x: t = sqrt(2 h / g) = 0.5 s.
  const auto l = ballistic_landing({{0.0, 0.0, kG / 8.0}, {1.0, 0.0, 0.0}});
  ASSERT_TRUE(l.has_value());
  EXPECT_NEAR(l->flight_time_s, 0.5, 1e-12);
  EXPECT_NEAR(l->position_m.x(), 0.5, 1e-12);
  EXPECT_NEAR(l->radius_m, 0.5, 1e-12);
  EXPECT_NEAR(l->angle_deg, 0.0, 1e-12);
  EXPECT_EQ(l->position_m.z(), 0.0);
}

TEST(FlightBallistic, RangeFormulaFromTheFloor) {
  // Launched from the floor at speed v and elevation theta: range v^2 sin(2 theta) / g, along the
  // horizontal direction at 30 degrees.
  for (const double theta_deg : {15.0, 30.0, 45.0, 70.0}) {
    const double v = 3.0;
    const double th = theta_deg * std::numbers::pi / 180.0;
    const double az = std::numbers::pi / 6.0;
    const Eigen::Vector3d vel(v * std::cos(th) * std::cos(az), v * std::cos(th) * std::sin(az),
                              v * std::sin(th));
    const auto l = ballistic_landing({{0.0, 0.0, 0.0}, vel});
    ASSERT_TRUE(l.has_value());
    EXPECT_NEAR(l->radius_m, v * v * std::sin(2 * th) / kG, 1e-12) << theta_deg;
    EXPECT_NEAR(l->angle_deg, 30.0, 1e-9) << theta_deg;
  }
}

TEST(FlightBallistic, RefusesAReleaseBelowTheFloorOrNotFinite) {
  EXPECT_FALSE(ballistic_landing({{0.0, 0.0, -1.0}, {0.0, 0.0, -1.0}}).has_value());
  EXPECT_FALSE(ballistic_landing({{0.0, 0.0, -0.1}, {0.0, 0.0, 5.0}}).has_value());
  EXPECT_FALSE(ballistic_landing({{0.0, NAN, 1.0}, {0.0, 0.0, 0.0}}).has_value());
}

TEST(FlightAdapted, WithoutDragOrSpeedPenaltyItIsBallistic) {
  AdaptedFlightParameters p;
  p.angle_penalty = 0.0;
  p.radius_penalty = 0.0;
  p.drag_per_m = 0.0;
  for (const ReleaseState& r : {ReleaseState{{0.43, 0.1, 0.34}, {0.3, 0.05, -0.02}},
                                ReleaseState{{0.2, -0.3, 0.05}, {-0.4, 0.2, 1.5}},
                                ReleaseState{{0.6, 0.0, 1.2}, {0.0, 0.0, 0.0}}}) {
    const auto a = adapted_landing(r, 40.0, 0.5, p);
    const auto b = ballistic_landing(r);
    ASSERT_TRUE(a && b);
    EXPECT_NEAR((a->position_m - b->position_m).norm(), 0.0, 1e-9);
    EXPECT_NEAR(a->flight_time_s, b->flight_time_s, 1e-9);
    EXPECT_NEAR(a->angle_deg, b->angle_deg, 1e-9);
  }
}

TEST(FlightAdapted, DragShortensTheThrow) {
  const ReleaseState r{{0.4, 0.0, 0.4}, {2.0, 0.0, 1.0}};
  const auto ballistic = ballistic_landing(r);
  double previous = ballistic->radius_m;
  for (const double c : {0.05, 0.184, 0.5, 2.0}) {
    const auto d = drag_landing(r, c, kG, 1e-3, 10.0);
    ASSERT_TRUE(d.has_value());
    EXPECT_LT(d->radius_m, previous) << c;  // more drag, shorter
    EXPECT_NEAR(d->angle_deg, 0.0, 1e-12);
    previous = d->radius_m;
  }
}

TEST(FlightAdapted, DragStepConvergesAndMatchesTheVerticalClosedForm) {
  // Straight drop with drag: z(t) = z0 - ln(cosh(t sqrt(g c))) / c. The landing time from RK4 +
  // Hermite agrees with the closed form to better than 1e-9 s.
  const double c = 0.184;
  const double z0 = 1.5;
  const double t_closed = std::acosh(std::exp(c * z0)) / std::sqrt(kG * c);
  const auto d = drag_landing({{0.5, 0.0, z0}, {0.0, 0.0, 0.0}}, c, kG, 1e-3, 10.0);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(d->flight_time_s, t_closed, 1e-9);
  EXPECT_NEAR(d->position_m.x(), 0.5, 1e-12);
  // Halving the step changes an oblique landing by less than 1e-9 m.
  const ReleaseState r{{0.4, 0.1, 0.4}, {2.0, 0.5, 1.0}};
  const auto coarse = drag_landing(r, c, kG, 2e-3, 10.0);
  const auto fine = drag_landing(r, c, kG, 1e-3, 10.0);
  EXPECT_LT((coarse->position_m - fine->position_m).norm(), 1e-9);
}

TEST(FlightAdapted, SpeedFactorFallsForSidewaysAndShortThrows) {
  const AdaptedFlightParameters p;
  EXPECT_DOUBLE_EQ(release_speed_factor(p, 0.0, 0.7), 1.0);
  EXPECT_DOUBLE_EQ(release_speed_factor(p, 0.0, 0.8), 1.0);
  EXPECT_NEAR(release_speed_factor(p, 45.0, 0.7), 0.75, 1e-12);
  EXPECT_NEAR(release_speed_factor(p, -45.0, 0.7), 0.75, 1e-12);
  EXPECT_NEAR(release_speed_factor(p, 0.0, 0.5), 0.80, 1e-12);
  EXPECT_NEAR(release_speed_factor(p, 45.0, 0.5), 0.55, 1e-12);
  EXPECT_DOUBLE_EQ(release_speed_factor(p, 180.0, 0.0), p.min_factor);
  // A slower release lands shorter than the ballistic one from the same state.
  const ReleaseState r{{0.43, 0.0, 0.34}, {0.3, 0.0, -0.02}};
  const auto adapted = adapted_landing(r, 45.0, 0.5);
  ASSERT_TRUE(adapted.has_value());
  EXPECT_LT(adapted->radius_m, ballistic_landing(r)->radius_m);
  EXPECT_NEAR(adapted->launch_velocity_mps.norm(), 0.55 * r.velocity_mps.norm(), 1e-12);
}

TEST(FlightModels, NamesAndDispatch) {
  EXPECT_EQ(flight_model_from_string("ballistic"), FlightModel::ballistic);
  EXPECT_EQ(flight_model_from_string("adapted"), FlightModel::adapted);
  EXPECT_FALSE(flight_model_from_string("drag").has_value());
  EXPECT_STREQ(to_string(FlightModel::adapted), "adapted");
  const ReleaseState r{{0.43, 0.0, 0.34}, {0.3, 0.0, -0.02}};
  EXPECT_EQ(land(FlightModel::ballistic, r, 45.0, 0.5)->position_m,
            ballistic_landing(r)->position_m);
  EXPECT_EQ(land(FlightModel::adapted, r, 45.0, 0.5)->position_m,
            adapted_landing(r, 45.0, 0.5)->position_m);
}

}  // namespace
}  // namespace datethin::robot
