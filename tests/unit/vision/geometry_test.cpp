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
  EXPECT_NEAR(r.along_axis_px, 200.0, 1e-3);
  EXPECT_NEAR(r.across_axis_px, 40.0, 1e-3);
  EXPECT_NEAR(r.angle_deg, 20.0, 1e-3);
  EXPECT_NEAR(r.axis_down.y(), std::cos(20.0 * std::numbers::pi / 180.0), 1e-6);
  EXPECT_LT(r.axis_down.x(), 0.0);
  // The pixel-cell correction adds one pixel to each side.
  const dv::PixelRectangle cells = dv::measure_rectangle(pts, kCam, 0.5);
  EXPECT_NEAR(cells.along_axis_px, 201.0, 1e-3);
}

TEST(VisionGeometry, AxisAngleIsFromTheDownwardVerticalPositiveLeaningLeft) {
  EXPECT_NEAR(dv::axis_angle_deg({0, 1}), 0.0, 1e-12);
  EXPECT_NEAR(dv::axis_angle_deg({-1, 1}), 45.0, 1e-12);
  EXPECT_NEAR(dv::axis_angle_deg({1, 1}), -45.0, 1e-12);
  EXPECT_NEAR(dv::axis_angle_deg({-1, 0}), 90.0, 1e-12);
  EXPECT_FALSE(dv::axis_above_horizontal({-1, 0}));
  EXPECT_TRUE(dv::axis_above_horizontal({1, 0}));  // -90 is outside (-90, 90]
  EXPECT_TRUE(dv::axis_above_horizontal({0.2, -1}));
}

TEST(VisionGeometry, BoxAlongAnAxisHasItsExtentsAlongAndAcross) {
  // A near-square: the minimum-area box may take either side as the long one; the box along a
  // given axis does not care.
  const auto pts = rectangle_points({320, 240}, 100, 98, 30.0F);
  const double a = 30.0 * std::numbers::pi / 180.0;
  const Eigen::Vector2d along_98(-std::sin(a), std::cos(a));  // the 98 px side, pointing down
  const dv::PixelRectangle r = dv::measure_along_axis(pts, kCam, along_98, 0.0);
  EXPECT_NEAR(r.along_axis_px, 98.0, 1e-3);
  EXPECT_NEAR(r.across_axis_px, 100.0, 1e-3);
  EXPECT_NEAR(r.angle_deg, 30.0, 1e-9);
  // Its corners are the rectangle's.
  for (const auto& c : r.corners_image) {
    double nearest = 1e9;
    for (const auto& p : pts) nearest = std::min(nearest, static_cast<double>(cv::norm(c - p)));
    EXPECT_LT(nearest, 1e-3);
  }
}

TEST(VisionGeometry, SpikeletAxisRunsFromTheBundlingPointToTheCentroid) {
  const auto axis = dv::spikelet_axis({100, 100}, {70, 140});
  ASSERT_TRUE(axis.has_value());
  EXPECT_NEAR(axis->x(), -0.6, 1e-12);
  EXPECT_NEAR(axis->y(), 0.8, 1e-12);
  EXPECT_FALSE(dv::spikelet_axis({100, 100}, {100, 100}).has_value());
}

TEST(VisionGeometry, NonSquarePixelsAreMeasuredInFxUnits) {
  dv::CameraIntrinsics k = kCam;
  k.fy_px = 250.0;  // every image row is two fx-pixels tall
  const auto pts = rectangle_points({320, 240}, 20, 100, 0.0F);
  const dv::PixelRectangle r = dv::measure_rectangle(pts, k, 0.0);
  EXPECT_NEAR(r.along_axis_px, 200.0, 1e-3);
  EXPECT_NEAR(r.across_axis_px, 20.0, 1e-3);
}

TEST(VisionGeometry, DistortionIsUndoneAndRedone) {
  dv::CameraIntrinsics k = kCam;
  k.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};
  const std::vector<cv::Point2f> image{{100, 80}, {500, 400}, {320, 240}};
  const auto ideal = dv::to_ideal(image, k);
  const auto back = dv::from_ideal(ideal, k);
  for (std::size_t i = 0; i < image.size(); ++i)
    EXPECT_NEAR(cv::norm(back[i] - image[i]), 0.0, 0.05);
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
  dv::PerceptionInput in{img,          false,        kCam,        Eigen::Isometry3d::Identity(),
                         std::nullopt, std::nullopt, std::nullopt};
  dv::PerceptionResult r = dv::perceive(in);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.quality_flags & dv::quality::kCutByBorder);
  EXPECT_TRUE(r.quality_flags & dv::quality::kNoSonar);
  EXPECT_FALSE(r.quality_flags & dv::quality::kFewSpikeletPixels);
  // Moved inside, with an implausible range: 200 rows of pixel cells are LS = 200 px at 10 m / 500
  // px.
  img.setTo(cv::Scalar(220, 210, 200));
  cv::rectangle(img, cv::Rect(200, 100, 120, 200), cv::Scalar(62, 164, 222), cv::FILLED);
  in.range = dv::RangeMeasurement{.range_m = 10.0};
  r = dv::perceive(in);
  // A strand block without fruit: nowhere do fruitlets start.
  EXPECT_EQ(r.quality_flags,
            dv::quality::kRangeImplausible | dv::quality::kFirstFruitletUnmeasured);
  EXPECT_NEAR(r.rectangle.along_axis_px, 200.0, 1e-3);
  EXPECT_NEAR(r.spikelet_length_cm, 200.0 * r.bundling_depth_m / 500.0 * 100.0, 1e-9);
  // A few pixels only.
  img.setTo(cv::Scalar(220, 210, 200));
  cv::circle(img, {300, 200}, 3, cv::Scalar(62, 164, 222), cv::FILLED);
  in.range = dv::RangeMeasurement{.range_m = 1.6};
  r = dv::perceive(in);
  EXPECT_TRUE(r.quality_flags & dv::quality::kFewSpikeletPixels);
  // Nothing at all: no rectangle, no crash.
  img.setTo(cv::Scalar(220, 210, 200));
  r = dv::perceive(in);
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.quality_flags & dv::quality::kFewSpikeletPixels);
}

namespace {

// Painted bunches in the renderer's material colours (perception.hpp's ColourModel): a rachis band
// from the top, strands below it, fruit below the strands.
const cv::Scalar kPaintSky(220, 210, 200);
const cv::Scalar kPaintRachis(54, 125, 180);  // hue 33.8, saturation 0.70
const cv::Scalar kPaintStrand(62, 164, 222);  // hue 38.3, saturation 0.72
const cv::Scalar kPaintFruit(63, 180, 159);   // hue 70.8, saturation 0.65

dv::PerceptionInput painted_input(const cv::Mat& img) {
  dv::PerceptionInput in{img,          false,        kCam,        Eigen::Isometry3d::Identity(),
                         std::nullopt, std::nullopt, std::nullopt};
  in.range = dv::RangeMeasurement{.range_m = 1.6};
  return in;
}

// The painted bunch of the bundling-point, FD and lit-fruit tests: a vertical rachis ending at
// y = 140, strands below it to y = 240 and fruit to y = 400 (strands to y = 400 without fruit).
cv::Mat painted_bunch(bool with_fruit) {
  cv::Mat img(480, 640, CV_8UC3, kPaintSky);
  cv::rectangle(img, cv::Rect(314, 10, 12, 130), kPaintRachis, cv::FILLED);
  cv::rectangle(img, cv::Rect(260, 140, 120, with_fruit ? 100 : 260), kPaintStrand, cv::FILLED);
  if (with_fruit) cv::rectangle(img, cv::Rect(260, 240, 120, 160), kPaintFruit, cv::FILLED);
  return img;
}

dv::PerceptionInput painted_input(const cv::Mat& img, int whorl, int epoch) {
  dv::PerceptionInput in = painted_input(img);
  in.whorl = whorl;
  in.epoch = epoch;
  return in;
}

dv::PerceptionParams uncalibrated() {
  dv::PerceptionParams params;
  params.calibration = {};
  return params;
}

const cv::Scalar kPaintLitFruit(98, 180,
                                182);  // hue 58.6, saturation 0.46: below the fruit band's 0.605

void paint_square(cv::Mat& img, cv::Point2f centre, float side, float angle_deg,
                  const cv::Scalar& colour) {
  cv::Point2f c[4];
  cv::RotatedRect(centre, cv::Size2f(side, side * 0.97F), angle_deg).points(c);
  std::vector<cv::Point> poly;
  for (const auto& p : c)
    poly.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  cv::fillConvexPoly(img, poly, colour);
}

}  // namespace

TEST(VisionAxisRule, NearSquareSilhouetteBelowTheRachisKeepsAnUprightAxis) {
  // The minimum-area box of a near-square turned 30 degrees reads AS as 30 or -60; the axis from
  // the bundling point to the centroid stays vertical whatever the square's turn.
  for (const float turn : {30.0F, -40.0F, 45.0F}) {
    cv::Mat img(480, 640, CV_8UC3, kPaintSky);
    cv::rectangle(img, cv::Rect(314, 10, 12, 190), kPaintRachis, cv::FILLED);
    paint_square(img, {320, 250}, 170, turn, kPaintStrand);
    const dv::PerceptionResult r = dv::perceive(painted_input(img));
    ASSERT_TRUE(r.found);
    ASSERT_TRUE(r.bundling_point_from_rachis);
    EXPECT_NEAR(r.spikelet_angle_deg, 0.0, 2.0) << "square turned " << turn;
    EXPECT_FALSE(r.quality_flags & dv::quality::kAxisAboveHorizontal);
  }
}

TEST(VisionAxisRule, SilhouetteOffToTheLeftLeansTheAxisLeft) {
  cv::Mat img(480, 640, CV_8UC3, kPaintSky);
  cv::rectangle(img, cv::Rect(394, 10, 12, 150), kPaintRachis, cv::FILLED);
  // The square's centroid 120 px left of and 120 px below the rachis's end: AS = +45 degrees.
  paint_square(img, {280, 250}, 150, 10.0F, kPaintStrand);
  cv::rectangle(img, cv::Rect(330, 140, 80, 50), kPaintStrand,
                cv::FILLED);  // strands joining it to the rachis
  const dv::PerceptionResult r = dv::perceive(painted_input(img));
  ASSERT_TRUE(r.bundling_point_from_rachis);
  cv::Mat strands;
  cv::inRange(img, kPaintStrand, kPaintStrand, strands);
  const cv::Moments m = cv::moments(strands, true);
  const Eigen::Vector2d to_centroid =
      Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00) - r.bundling_point_px;
  EXPECT_NEAR(r.spikelet_angle_deg, dv::axis_angle_deg(to_centroid.normalized()), 0.5);
  EXPECT_GT(r.spikelet_angle_deg, 30.0);
}

TEST(VisionAxisRule, AxisAboveTheHorizontalIsFlagged) {
  // Rachis below the strands: the spikelets rise from the bundling point.
  cv::Mat img(480, 640, CV_8UC3, kPaintSky);
  cv::rectangle(img, cv::Rect(314, 300, 12, 150), kPaintRachis, cv::FILLED);
  cv::rectangle(img, cv::Rect(260, 120, 120, 181), kPaintStrand, cv::FILLED);
  const dv::PerceptionResult r = dv::perceive(painted_input(img));
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.quality_flags & dv::quality::kAxisAboveHorizontal);
}

TEST(VisionFirstFruitlet, FdIsTheAxialDistanceWhereFruitOutnumbersStrands) {
  cv::Mat img = painted_bunch(true);
  const dv::PerceptionInput in = painted_input(img, 1, 2);
  const dv::PerceptionParams none = uncalibrated();
  const dv::PerceptionResult r = dv::perceive(in, none);
  ASSERT_FALSE(r.quality_flags & dv::quality::kFirstFruitletUnmeasured);
  const double along_px = 240.0 - r.bundling_point_px.y();
  EXPECT_NEAR(r.first_fruitlet_distance_cm, along_px * r.cm_per_px, 3.0 * r.cm_per_px);
  // The combination's calibration is applied to the crossing: scale then offset.
  dv::PerceptionParams calibrated = none;
  calibrated.calibration[*dv::calibration_index(1, 2)] = {.bundling_point_shift_cm = 0.0,
                                                          .first_fruitlet_scale = 2.0,
                                                          .first_fruitlet_offset_cm = -1.5};
  EXPECT_DOUBLE_EQ(dv::perceive(in, calibrated).first_fruitlet_distance_cm,
                   2.0 * r.first_fruitlet_distance_cm - 1.5);
}

TEST(VisionFirstFruitlet, TheFruitsQuantilesAreReadAndWeighted) {
  // Fruit fills 120 px x 160 rows from 100 px below the bundling point: a share q of its pixels
  // lies within 100 + 160 q px along the axis.
  cv::Mat img = painted_bunch(true);
  const dv::PerceptionInput in = painted_input(img, 1, 2);
  const dv::PerceptionParams none = uncalibrated();
  const dv::PerceptionResult r = dv::perceive(in, none);
  ASSERT_FALSE(r.quality_flags & dv::quality::kFirstFruitletUnmeasured);
  const double fruit_start_px = 240.0 - r.bundling_point_px.y();
  for (std::size_t q = 0; q < dv::kFirstFruitletQuantiles.size(); ++q) {
    const double expected_px = fruit_start_px + 160.0 * dv::kFirstFruitletQuantiles[q];
    EXPECT_NEAR(r.first_fruit_quantiles_cm[q], expected_px * r.cm_per_px, 1.5 * r.cm_per_px)
        << "quantile " << q;
  }
  EXPECT_DOUBLE_EQ(r.first_fruitlet_distance_cm, r.first_fruitlet_crossing_cm);
  dv::PerceptionParams weighted = none;
  auto& cal = weighted.calibration[*dv::calibration_index(1, 2)];
  cal.first_fruitlet_scale = 0.5;
  cal.first_fruitlet_quantile_weights[3] = 0.25;  // the 5 % quantile
  EXPECT_NEAR(dv::perceive(in, weighted).first_fruitlet_distance_cm,
              0.5 * r.first_fruitlet_crossing_cm + 0.25 * r.first_fruit_quantiles_cm[3], 1e-9);
}

TEST(VisionBundlingPoint, TheCombinationsShiftMovesItAlongTheRachisTowardTheSpikelets) {
  cv::Mat img = painted_bunch(false);
  const dv::PerceptionInput in = painted_input(img, 2, 3);
  const dv::PerceptionParams none = uncalibrated();
  const dv::PerceptionResult plain = dv::perceive(in, none);
  dv::PerceptionParams shifted = none;
  shifted.calibration[*dv::calibration_index(2, 3)].bundling_point_shift_cm = 5.0;
  const dv::PerceptionResult r = dv::perceive(in, shifted);
  ASSERT_TRUE(r.bundling_point_from_rachis);
  EXPECT_NEAR(r.bundling_point_px.x(), plain.bundling_point_px.x(), 0.5);
  EXPECT_NEAR((r.bundling_point_px.y() - plain.bundling_point_px.y()) * r.cm_per_px, 5.0, 0.05);
}

TEST(VisionLitFruit, ALitCentreInsideTheFruitIsFruitAndTheSameColourOutsideIsNot) {
  cv::Mat img = painted_bunch(true);
  cv::rectangle(img, cv::Rect(300, 300, 5, 4), kPaintLitFruit,
                cv::FILLED);  // a highlight inside the fruit
  cv::rectangle(img, cv::Rect(390, 300, 5, 4), kPaintLitFruit,
                cv::FILLED);  // 10 px off the bunch's edge
  const dv::PerceptionResult r = dv::perceive(painted_input(img));
  const dv::Segmentation& seg = r.segmentation;
  ASSERT_TRUE(r.found);
  const auto in_fruit = [&](int x, int y) {
    return seg.fruitlets.at<std::uint8_t>(y - seg.bounds.y, x - seg.bounds.x) != 0;
  };
  for (int y = 300; y < 304; ++y) {
    for (int x = 300; x < 305; ++x) {
      EXPECT_TRUE(in_fruit(x, y)) << x << "," << y;
      EXPECT_NE(seg.spikelets.at<std::uint8_t>(y, x), 0) << x << "," << y;
    }
  }
  EXPECT_EQ(seg.spikelets.at<std::uint8_t>(302, 392), 0);
  EXPECT_EQ(seg.fruitlet_pixels, 120 * 160);
  EXPECT_EQ(seg.spikelet_pixels, 120 * 260);
}

TEST(VisionLitFruit, AGapLongerThanAHighlightStaysOpen) {
  // A 20 px wide lit band across the fruit: longer than the 10 px gap a highlight fills at 640x480.
  cv::Mat img = painted_bunch(true);
  cv::rectangle(img, cv::Rect(310, 250, 20, 100), kPaintLitFruit, cv::FILLED);
  const dv::PerceptionResult r = dv::perceive(painted_input(img));
  EXPECT_EQ(r.segmentation.spikelets.at<std::uint8_t>(300, 320), 0);
  EXPECT_EQ(r.segmentation.fruitlet_pixels, 120 * 160 - 20 * 100);
}

TEST(VisionBundlingPoint, TheDomeFeaturesAreTheSlicesExtentsAndAreas) {
  // A 120 px wide block of strands below a vertical rachis: every 1 cm slice below its top spans
  // 60 px to either side of the band and holds 120 px x 1 cm of mask.
  cv::Mat img = painted_bunch(false);
  const dv::PerceptionInput in = painted_input(img, 2, 3);
  const dv::PerceptionParams none = uncalibrated();
  const dv::PerceptionResult r = dv::perceive(in, none);
  ASSERT_TRUE(r.bundling_point_from_rachis);
  const double cm = r.cm_per_px;
  const auto& f = r.bundling_point_features;
  for (std::size_t j = 0; j < static_cast<std::size_t>(dv::kDomeSlices); ++j) {
    EXPECT_NEAR(f[dv::kDomeSlices + j] - f[j], 119.0 * cm, 1.5 * cm) << "slice " << j;
    EXPECT_NEAR(f[j] + f[dv::kDomeSlices + j], 0.0, 2.0 * cm)
        << "slice " << j;  // centred on the band
    // 1 cm of rows, give or take the one row that rounds into the next slice.
    EXPECT_NEAR(f[2 * dv::kDomeSlices + j], 120.0 * cm, 1.05 * 120.0 * cm * cm) << "slice " << j;
  }
  EXPECT_NEAR(f[3 * dv::kDomeSlices], 130.0 * cm,
              1.0 * cm);  // the centroid lies 130 px below the top
  EXPECT_NEAR(f[3 * dv::kDomeSlices + 1], 0.0, 1.0 * cm);
  EXPECT_NEAR(f[3 * dv::kDomeSlices + 2], 0.0, 1.0);  // the band hangs vertically
}

TEST(VisionBundlingPoint, TheDomeWeightsMoveItByTheirFeatures) {
  cv::Mat img = painted_bunch(false);
  const dv::PerceptionInput in = painted_input(img, 2, 3);
  const dv::PerceptionParams none = uncalibrated();
  const dv::PerceptionResult plain = dv::perceive(in, none);
  dv::PerceptionParams weighted = none;
  auto& cal = weighted.calibration[*dv::calibration_index(2, 3)];
  cal.bundling_point_shift_cm = 1.0;
  const std::size_t width_of_slice_3 = dv::kDomeSlices + 2;
  cal.bundling_point_weights[width_of_slice_3] = 0.25;
  const dv::PerceptionResult r = dv::perceive(in, weighted);
  const double expected_cm = 1.0 + 0.25 * plain.bundling_point_features[width_of_slice_3];
  EXPECT_NEAR(r.bundling_point_px.x(), plain.bundling_point_px.x(), 0.5);
  EXPECT_NEAR((r.bundling_point_px.y() - plain.bundling_point_px.y()) * r.cm_per_px, expected_cm,
              0.05);
}

TEST(VisionBundlingPoint, AnImplausibleRangeAppliesNoCalibration) {
  // A range of 0.1 mm would turn the 3rd epoch's 10 cm shift into millions of pixels.
  cv::Mat img = painted_bunch(true);
  dv::PerceptionInput in = painted_input(img, 3, 3);
  in.range->range_m = 1e-4;
  const dv::PerceptionResult r = dv::perceive(in);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.quality_flags & dv::quality::kRangeImplausible);
  EXPECT_GT(r.bundling_point_px.y(), 100.0);
  EXPECT_LT(r.bundling_point_px.y(), 160.0);  // on the bunch, not shifted off the image
}
