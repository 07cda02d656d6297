// The bunch-generator's pure parts, without DDS: the sway pendulum, the elapsed-time counter, the
// mix draw, input checks, poses from config, and the truth sample built from a bunch.
#include "generator_config.hpp"
#include "generator_logic.hpp"
#include "samples.hpp"
#include "sway.hpp"

#include "datethin/bunch/ground_truth.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <set>

namespace db = datethin::bunch;
namespace gen = datethin::generator;

namespace {
constexpr std::int64_t kSecond = 1'000'000'000;

gen::SwayMotion test_sway() {
  gen::SwayMotion sway;
  sway.pivot_m = Eigen::Vector3d(1.6, 0.0, 2.0);
  sway.axis = Eigen::Vector3d::UnitX();
  sway.amplitude_deg = 5.0;
  sway.period_s = 4.0;
  sway.phase_rad = 0.0;
  sway.start_time_ns = 100 * kSecond;
  return sway;
}
}  // namespace

TEST(BunchGeneratorSway, AngleFollowsTheSineOfTheDocumentedFormula) {
  const auto sway = test_sway();
  EXPECT_NEAR(sway.angle_deg_at(sway.start_time_ns), 0.0, 1e-12);
  EXPECT_NEAR(sway.angle_deg_at(sway.start_time_ns + kSecond), 5.0, 1e-9);       // quarter period
  EXPECT_NEAR(sway.angle_deg_at(sway.start_time_ns + 3 * kSecond), -5.0, 1e-9);  // three quarters
  // Periodic, also before the start time and hours later.
  EXPECT_NEAR(sway.angle_deg_at(sway.start_time_ns - 3 * kSecond), 5.0, 1e-9);
  EXPECT_NEAR(sway.angle_deg_at(sway.start_time_ns + 3600 * kSecond + kSecond), 5.0, 1e-9);
  gen::SwayMotion still = sway;
  still.amplitude_deg = 0.0;
  EXPECT_EQ(still.angle_deg_at(sway.start_time_ns + kSecond), 0.0);
}

TEST(BunchGeneratorSway, PoseTurnsAboutThePivotAndKeepsDistances) {
  const auto sway = test_sway();
  Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();
  rest.translation() = Eigen::Vector3d(1.6, 0.0, 1.2);
  const Eigen::Isometry3d moved = sway.pose_at(rest, sway.start_time_ns + kSecond);
  const Eigen::Vector3d bundling_rest = rest.translation();
  const Eigen::Vector3d bundling_moved = moved.translation();
  EXPECT_NEAR((bundling_moved - sway.pivot_m).norm(), (bundling_rest - sway.pivot_m).norm(), 1e-12);
  const double angle = std::acos((bundling_rest - sway.pivot_m)
                                     .normalized()
                                     .dot((bundling_moved - sway.pivot_m).normalized()));
  EXPECT_NEAR(angle * 180.0 / std::numbers::pi, 5.0, 1e-9);
  EXPECT_NEAR(bundling_moved.x(), bundling_rest.x(),
              1e-12);  // a swing about x stays in the y-z plane
  EXPECT_TRUE(sway.pose_at(rest, sway.start_time_ns).isApprox(rest, 1e-12));
}

TEST(BunchGeneratorSway, MakeSwayHangsTheBunchBelowItsPivotAndDrawsOnePhase) {
  const db::Bunch bunch = db::generate_bunch(db::Whorl::first, db::Epoch::first, 5);
  const db::PinholeCamera camera;
  const Eigen::Isometry3d rest = db::default_bunch_pose(bunch, camera);
  db::Engine a(3), b(3);
  const auto sway = gen::make_sway(bunch, rest, {4.0, 6.0, 0.0, 0.4}, 7, a);
  const auto again = gen::make_sway(bunch, rest, {4.0, 6.0, 0.0, 0.4}, 7, b);
  EXPECT_EQ(sway.phase_rad, again.phase_rad);
  EXPECT_GE(sway.phase_rad, 0.0);
  EXPECT_LT(sway.phase_rad, 2.0 * std::numbers::pi);
  EXPECT_GT(sway.pivot_m.z(), db::bundling_point_base_m(bunch, rest).z() + 0.4);
  EXPECT_NEAR(sway.axis.norm(), 1.0, 1e-12);
  EXPECT_EQ(sway.start_time_ns, 7);
}

TEST(BunchGeneratorElapsedClock, CountsRuntimeSecondsAndIgnoresClockSwitches) {
  gen::ElapsedClock clock;
  EXPECT_EQ(clock.update(1000 * kSecond, false), 0.0);
  EXPECT_NEAR(clock.update(1002 * kSecond, false), 2.0, 1e-12);
  // SimClock appears at simulated time 5 s: no leap back or forth.
  EXPECT_NEAR(clock.update(5 * kSecond, true), 2.0, 1e-12);
  EXPECT_NEAR(clock.update(8 * kSecond, true), 5.0, 1e-12);
  EXPECT_NEAR(clock.update(7 * kSecond, true), 5.0,
              1e-12);  // backwards (a restarted clock owner): not subtracted
  EXPECT_NEAR(clock.update(9 * kSecond, true), 7.0, 1e-12);  // and counted on from the new time
}

TEST(BunchGeneratorMix, DrawsAreDeterministicAndCoverAllNineCombinations) {
  db::Engine a(99), b(99);
  std::set<std::pair<int, int>> seen;
  for (int i = 0; i < 500; ++i) {
    const auto x = gen::draw_combination(a);
    const auto y = gen::draw_combination(b);
    EXPECT_EQ(x, y);
    seen.insert({static_cast<int>(x.first), static_cast<int>(x.second)});
  }
  EXPECT_EQ(seen.size(), 9u);
}

TEST(BunchGeneratorInputs, TaskOutcomeChecksNameTheProblem) {
  datethin_TaskOutcome o{};
  o.task_id = 5;
  o.bunch_id = 5;
  EXPECT_FALSE(gen::check_task_outcome(o).has_value());
  o.bunch_id = 0;  // unknown bunch is fine
  EXPECT_FALSE(gen::check_task_outcome(o).has_value());
  o.bunch_id = 6;
  ASSERT_TRUE(gen::check_task_outcome(o).has_value());
  EXPECT_THAT(gen::check_task_outcome(o)->reason(), testing::HasSubstr("differs from task_id 5"));
  o.bunch_id = 5;
  const std::uint32_t not_a_status = 17;  // as it may arrive; a cast to the enum would be UB
  std::memcpy(&o.status, &not_a_status, sizeof not_a_status);
  ASSERT_TRUE(gen::check_task_outcome(o).has_value());
  EXPECT_THAT(gen::check_task_outcome(o)->reason(), testing::HasSubstr("status 17"));
  o.status = datethin_STATUS_DONE;
  o.task_id = 0;
  EXPECT_TRUE(gen::check_task_outcome(o).has_value());
}

TEST(BunchGeneratorInputs, ArmStateChecksRefuseNanAndNonUnitQuaternions) {
  datethin_ArmState s{};
  s.tool_pose.orientation.w = 1.0;
  s.tool_pose.position_m = {0.5, 0.0, 1.0};
  EXPECT_FALSE(gen::check_arm_state(s).has_value());
  s.tool_pose.position_m.y = std::nan("");
  ASSERT_TRUE(gen::check_arm_state(s).has_value());
  EXPECT_THAT(gen::check_arm_state(s)->reason(), testing::HasSubstr("tool_pose.position_m.y"));
  s.tool_pose.position_m.y = 0.0;
  s.tool_pose.orientation.w = 2.0;
  ASSERT_TRUE(gen::check_arm_state(s).has_value());
  EXPECT_THAT(gen::check_arm_state(s)->reason(), testing::HasSubstr("orientation"));
}

TEST(BunchGeneratorConfig, DefaultCameraIsTheLibrarysAndAnglesTurnTheOpticalAxis) {
  const auto config = gen::config_schema().defaults();
  const auto camera = gen::camera_from_config(config, 1280, 960);
  const db::PinholeCamera library;
  EXPECT_TRUE(camera.base_T_camera.isApprox(library.base_T_camera, 1e-12));
  EXPECT_DOUBLE_EQ(camera.fx_px, library.fx_px);
  EXPECT_DOUBLE_EQ(camera.cx_px, library.cx_px);
  EXPECT_DOUBLE_EQ(camera.cy_px, library.cy_px);
  const auto small = gen::camera_from_config(config, 320, 240);
  EXPECT_DOUBLE_EQ(small.fx_px, 250.0);
  EXPECT_DOUBLE_EQ(small.cx_px, 159.5);
  const Eigen::Vector3d up =
      gen::camera_pose(Eigen::Vector3d::Zero(), 0.0, 30.0, 0.0).linear().col(2);
  EXPECT_NEAR(up.z(), 0.5, 1e-12);  // pitched up 30 degrees
  const Eigen::Vector3d left =
      gen::camera_pose(Eigen::Vector3d::Zero(), 90.0, 0.0, 0.0).linear().col(2);
  EXPECT_NEAR(left.y(), 1.0, 1e-12);  // yawed toward +y
}

TEST(BunchGeneratorConfig, SettingsTakeTheCommandLineOverTheConfig) {
  const auto config = gen::config_schema().defaults();
  gen::ServiceOptions options;
  options.width_px = 320;
  options.height_px = 240;
  options.outcome_timeout_s = 2.5;
  const auto s = gen::resolve_settings(config, options);
  EXPECT_EQ(s.fixed_camera.width_px, 320);
  EXPECT_EQ(s.outcome_timeout_s, 2.5);
  EXPECT_EQ(s.camera_rate_hz, 10.0);  // from the config
  options.mix = true;
  EXPECT_FALSE(gen::resolve_settings(config, options).whorl.has_value());
  const auto bad = gen::config_schema().validate(nlohmann::json{{"camera_id", ""}}, "test");
  EXPECT_THROW((void)gen::resolve_settings(bad, options), datethin::runtime::ConfigError);
}

TEST(BunchGeneratorSamples, TruthCarriesTheLibrarysGroundTruthInTheBaseFrame) {
  const db::Bunch bunch = db::generate_bunch(db::Whorl::second, db::Epoch::third, 21);
  const db::PinholeCamera camera;
  const Eigen::Isometry3d rest = db::default_bunch_pose(bunch, camera);
  db::Engine phase(1);
  const auto sway = gen::make_sway(bunch, rest, {}, 0, phase);
  gen::TruthSample truth(77, bunch, rest, sway, camera);
  const auto& t = truth.sample();
  EXPECT_EQ(t.bunch_id, 77u);
  EXPECT_EQ(t.seed, 21u);
  EXPECT_EQ(t.whorl, datethin_WHORL_2);
  EXPECT_EQ(t.epoch, datethin_EPOCH_3);
  EXPECT_EQ(t.fruitlet_load, static_cast<std::uint32_t>(db::fruitlet_load(bunch)));
  const db::AxialTruth axial = db::axial_truth(bunch, rest, camera);
  EXPECT_DOUBLE_EQ(t.remaining_length_cm, axial.remaining_length_cm);
  EXPECT_EQ(t.target_fruits_left, static_cast<std::uint32_t>(axial.target_fruits_left));
  EXPECT_EQ(t.target_fruitlets_per_spikelet, 16u);
  EXPECT_DOUBLE_EQ(t.drawn_parameters[0], bunch.parameters.p1_rachis_width_cm);
  EXPECT_DOUBLE_EQ(t.drawn_parameters[17], bunch.parameters.p18_bending);
  ASSERT_EQ(t.spikelets._length, bunch.spikelets.size());
  const auto& first = t.spikelets._buffer[0];
  const Eigen::Vector3d v0 = db::to_base_m(rest, bunch.spikelets[0].control_cm[0]);
  EXPECT_DOUBLE_EQ(first.bezier_control_points_m[0].x, v0.x());
  EXPECT_DOUBLE_EQ(first.length_m, 0.01 * bunch.spikelets[0].length_cm);
  EXPECT_EQ(first.fruitlets._length, bunch.spikelets[0].fruitlets.size());
  const Eigen::Vector3d bp = db::bundling_point_base_m(bunch, rest);
  EXPECT_DOUBLE_EQ(t.bundling_point_m.z, bp.z());
  EXPECT_TRUE(gen::from_pose(t.bunch_pose).isApprox(rest, 1e-12));
  EXPECT_GT(t.target_fruits_left, 0u);
  EXPECT_LE(t.target_fruits_left, t.fruitlet_load);
}
