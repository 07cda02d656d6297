// The report's geometry on synthetic inputs: projection into an example frame and the cut error
// against a swaying target.
#include "report_page.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace datethin::report;

namespace {

// A camera at the origin looking along base +x: image right = base -y, image down = base -z.
ExampleFrame frame_looking_along_x() {
  ExampleFrame f;
  f.bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  f.intrinsics = {500.0, 500.0, 319.5, 239.5, {}};
  Eigen::Matrix3d r;
  r.col(0) = -Eigen::Vector3d::UnitY();  // camera x in base
  r.col(1) = -Eigen::Vector3d::UnitZ();  // camera y
  r.col(2) = Eigen::Vector3d::UnitX();   // camera z (optical axis)
  f.base_T_camera.linear() = r;
  return f;
}

}  // namespace

TEST(ReportProjection, PinholeThroughTheFramesPose) {
  const ExampleFrame f = frame_looking_along_x();
  const auto centre = project(f, {2.0, 0.0, 0.0});
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->x(), 319.5, 1e-9);
  EXPECT_NEAR(centre->y(), 239.5, 1e-9);
  // 0.2 m to the robot's right (-y) and 0.1 m down at 2 m: +50 px right, +25 px down.
  const auto p = project(f, {2.0, -0.2, -0.1});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 319.5 + 50.0, 1e-9);
  EXPECT_NEAR(p->y(), 239.5 + 25.0, 1e-9);
  EXPECT_FALSE(project(f, {-1.0, 0.0, 0.0}));  // behind the camera
}

TEST(ReportSway, CutErrorIsMeasuredAgainstTheMovedTarget) {
  RunData run;
  run.book.add_truth({1, 1, 1, 50.0, 10, {}});
  SwayRecord s;
  s.pivot_m = {1.5, 0.0, 2.0};
  s.axis = Eigen::Vector3d::UnitX();
  s.amplitude_deg = 10.0;
  s.period_s = 4.0;
  s.phase_rad = 0.0;
  s.start_time_ns = 0;
  s.bundling_point_m = {1.5, 0.0, 1.0};
  s.hanging_direction = -Eigen::Vector3d::UnitZ();
  run.sway[1] = s;
  // A quarter period after the start the pendulum is at +10 deg about x: the rest goal
  // (1.5, 0, 0.5), 1.5 m below the pivot, moves to pivot + R_x(10 deg) (0, 0, -1.5).
  const std::int64_t quarter_ns = 1'000'000'000;
  const double a = 10.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d moved(1.5, 1.5 * std::sin(a), 2.0 - 1.5 * std::cos(a));
  EXPECT_NEAR((s.at({1.5, 0.0, 0.5}, quarter_ns) - moved).norm(), 0.0, 1e-9);
  run.geometry[1].cut_position_m =
      moved + Eigen::Vector3d(0.0, 0.0, 0.004);  // 4 mm above the moving target
  run.outcome_source_ns[1] = quarter_ns;
  const auto errors = moving_target_errors_mm(run);
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_NEAR(errors[0], 4.0, 1e-6);
  // With the arm's path recorded, the target is taken at the moment the tool was at the cut (the
  // arm retreats afterwards, so the outcome comes later): the same 4 mm, not the later position.
  run.outcome_source_ns[1] = 3 * quarter_ns;
  run.executed[1] = {Eigen::Vector3d(1.0, 0.0, 1.0), *run.geometry[1].cut_position_m,
                     Eigen::Vector3d(1.2, 0.0, 0.6)};
  run.executed_source_ns[1] = {quarter_ns / 2, quarter_ns, 2 * quarter_ns};
  EXPECT_EQ(cut_source_ns(run, 1), quarter_ns);
  const auto at_cut = moving_target_errors_mm(run);
  ASSERT_EQ(at_cut.size(), 1U);
  EXPECT_NEAR(at_cut[0], 4.0, 1e-6);
}
