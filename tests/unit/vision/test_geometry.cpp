// Rectangle reading, AS convention, ideal pixels, range to 3-D, quality flags on synthetic shapes.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "datethin/vision/perception.hpp"

namespace dv = datethin::vision;

namespace {
const dv::CameraIntrinsics kCam{500, 500, 319.5, 239.5, {}};

std::vector<cv::Point2f> rectangle_points(cv::Point2f centre, float w, float h, float angle_deg) {
  cv::Point2f c[4];
  cv::RotatedRect(centre, cv::Size2f(w, h), angle_deg).points(c);
  return {c[0], c[1], c[2], c[3]};
}
}  // namespace

TEST(VisionGeometry, AngleFromVerticalConvention) {
  EXPECT_NEAR(dv::angle_from_vertical_deg({0, 1}), 0.0, 1e-12);
  EXPECT_NEAR(dv::angle_from_vertical_deg({0, -1}), 0.0, 1e-12);
  EXPECT_NEAR(dv::angle_from_vertical_deg({1, 0}), 90.0, 1e-12);
  EXPECT_NEAR(dv::angle_from_vertical_deg({-1, 0}), 90.0, 1e-12);  // -90 is not in the range
  EXPECT_NEAR(dv::angle_from_vertical_deg({1, -1}), 45.0, 1e-12);  // top leans right
  EXPECT_NEAR(dv::angle_from_vertical_deg({1, 1}), -45.0, 1e-12);  // top leans left
  EXPECT_NEAR(dv::angle_difference_deg(89.0, -89.0), -2.0, 1e-12);
  EXPECT_NEAR(dv::angle_difference_deg(10.0, 5.0), 5.0, 1e-12);
}

TEST(VisionGeometry, RectangleSidesAndAngle) {
  // A tall rectangle turned 20 degrees clockwise in the image: its top leans right, AS = +20.
  const float a = 20.0F;
  const auto pts = rectangle_points({320, 240}, 40, 200, a);
  const dv::PixelRectangle r = dv::measure_rectangle(pts, kCam, 0.0);
  EXPECT_NEAR(r.long_side_px, 200.0, 1e-3);
  EXPECT_NEAR(r.short_side_px, 40.0, 1e-3);
  EXPECT_NEAR(r.angle_deg, 20.0, 1e-3);
  EXPECT_NEAR(r.long_axis_down.y(), std::cos(20.0 * std::numbers::pi / 180.0), 1e-6);
  EXPECT_LT(r.long_axis_down.x(), 0.0);
  // The pixel-cell correction adds one pixel to each side.
  const dv::PixelRectangle cells = dv::measure_rectangle(pts, kCam, 0.5);
  EXPECT_NEAR(cells.long_side_px, 201.0, 1e-3);
}

TEST(VisionGeometry, NonSquarePixelsAreMeasuredInFxUnits) {
  dv::CameraIntrinsics k = kCam;
  k.fy_px = 250.0;  // every image row is two fx-pixels tall
  const auto pts = rectangle_points({320, 240}, 20, 100, 0.0F);
  const dv::PixelRectangle r = dv::measure_rectangle(pts, k, 0.0);
  EXPECT_NEAR(r.long_side_px, 200.0, 1e-3);
  EXPECT_NEAR(r.short_side_px, 20.0, 1e-3);
}

TEST(VisionGeometry, DistortionIsUndoneAndRedone) {
  dv::CameraIntrinsics k = kCam;
  k.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};
  const std::vector<cv::Point2f> image{{100, 80}, {500, 400}, {320, 240}};
  const auto ideal = dv::to_ideal(image, k);
  const auto back = dv::from_ideal(ideal, k);
  for (std::size_t i = 0; i < image.size(); ++i) EXPECT_NEAR(cv::norm(back[i] - image[i]), 0.0, 0.05);
  EXPECT_GT(cv::norm(ideal[0] - image[0]), 1.0);  // barrel distortion moved the corner point
}

TEST(VisionGeometry, RangeGivesThePointOnTheRay) {
  Eigen::Isometry3d base_T_camera = Eigen::Isometry3d::Identity();
  base_T_camera.translation() = Eigen::Vector3d(0, 0, 1.2);
  // Principal point at 2 m, sensor at the camera: straight ahead.
  dv::RangeMeasurement range{.range_m = 2.0, .sensor_position_base_m = base_T_camera.translation()};
  auto p = dv::point_on_ray_at_range({319.5, 239.5}, kCam, base_T_camera, range);
  ASSERT_TRUE(p.has_value());
  EXPECT_TRUE(p->isApprox(Eigen::Vector3d(0, 0, 3.2), 1e-12));
  // A sensor 10 cm to the side of the camera: the point is still on the ray, 2 m from the sensor.
  range.sensor_position_base_m = Eigen::Vector3d(0.1, 0, 1.2);
  p = dv::point_on_ray_at_range({400, 239.5}, kCam, base_T_camera, range);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR((*p - range.sensor_position_base_m).norm(), 2.0, 1e-12);
  const Eigen::Vector3d c = *p - base_T_camera.translation();
  EXPECT_NEAR(500.0 * c.x() / c.z() + 319.5, 400.0, 1e-9);
  // A sensor that cannot see that far along the ray: no point.
  range.sensor_position_base_m = Eigen::Vector3d(10, 0, 1.2);
  range.range_m = 1.0;
  EXPECT_FALSE(dv::point_on_ray_at_range({319.5, 239.5}, kCam, base_T_camera, range).has_value());
  range.range_m = std::nan("");
  EXPECT_FALSE(dv::point_on_ray_at_range({319.5, 239.5}, kCam, base_T_camera, range).has_value());
}

TEST(VisionGeometry, QualityFlagsOnPaintedShapes) {
  // A straw-coloured block (the strand colour) touching the left border.
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(220, 210, 200));
  cv::rectangle(img, cv::Rect(0, 100, 120, 200), cv::Scalar(62, 164, 222), cv::FILLED);
  dv::PerceptionInput in{img, false, kCam, Eigen::Isometry3d::Identity(), std::nullopt};
  dv::PerceptionResult r = dv::perceive(in);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.quality_flags & dv::quality::cut_by_border);
  EXPECT_TRUE(r.quality_flags & dv::quality::no_sonar);
  EXPECT_FALSE(r.quality_flags & dv::quality::few_spikelet_pixels);
  // Moved inside, with an implausible range: 200 rows of pixel cells are LS = 200 px at 10 m / 500 px.
  img.setTo(cv::Scalar(220, 210, 200));
  cv::rectangle(img, cv::Rect(200, 100, 120, 200), cv::Scalar(62, 164, 222), cv::FILLED);
  in.range = dv::RangeMeasurement{.range_m = 10.0};
  r = dv::perceive(in);
  EXPECT_EQ(r.quality_flags, dv::quality::range_implausible);
  EXPECT_NEAR(r.rectangle.long_side_px, 200.0, 1e-3);
  EXPECT_NEAR(r.spikelet_length_cm, 200.0 * r.bundling_depth_m / 500.0 * 100.0, 1e-9);
  // A few pixels only.
  img.setTo(cv::Scalar(220, 210, 200));
  cv::circle(img, {300, 200}, 3, cv::Scalar(62, 164, 222), cv::FILLED);
  in.range = dv::RangeMeasurement{.range_m = 1.6};
  r = dv::perceive(in);
  EXPECT_TRUE(r.quality_flags & dv::quality::few_spikelet_pixels);
  // Nothing at all: no rectangle, no crash.
  img.setTo(cv::Scalar(220, 210, 200));
  r = dv::perceive(in);
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.quality_flags & dv::quality::few_spikelet_pixels);
}
