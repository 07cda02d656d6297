#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/sonar.hpp"

namespace db = datethin::bunch;

TEST(Camera, DefaultPoseLooksAlongBaseX) {
  const db::PinholeCamera cam;
  EXPECT_EQ(cam.width_px, 1280);
  EXPECT_EQ(cam.height_px, 960);
  const auto centre = cam.project(Eigen::Vector3d(2.0, 0.0, 1.2));
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x(), cam.cx_px, 1e-9);
  EXPECT_NEAR(centre->y(), cam.cy_px, 1e-9);
  // Base +y (robot's left) appears left in the image, base +z up.
  EXPECT_LT(cam.project(Eigen::Vector3d(2.0, 0.1, 1.2))->x(), cam.cx_px);
  EXPECT_LT(cam.project(Eigen::Vector3d(2.0, 0.0, 1.3))->y(), cam.cy_px);
  EXPECT_NEAR(cam.project(Eigen::Vector3d(2.0, -0.2, 1.2))->x() - cam.cx_px, cam.fx_px * 0.1, 1e-9);
  EXPECT_FALSE(cam.project(Eigen::Vector3d(-1.0, 0.0, 1.2)).has_value());
  const db::PinholeCamera small = cam.resized(640, 480);
  EXPECT_DOUBLE_EQ(small.fx_px, 500.0);
  EXPECT_DOUBLE_EQ(small.cx_px, 319.5);
}

TEST(Camera, ArmMountedPoseComposes) {
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translation() = Eigen::Vector3d(0.5, 0, 1);
  Eigen::Isometry3d hand_eye = Eigen::Isometry3d::Identity();
  hand_eye.translation() = Eigen::Vector3d(0, 0, 0.1);
  EXPECT_TRUE(db::arm_mounted_camera_pose(tool, hand_eye)
                  .translation()
                  .isApprox(Eigen::Vector3d(0.5, 0, 1.1)));
}

class Rendering : public ::testing::Test {
 protected:
  db::PinholeCamera camera{db::PinholeCamera{}.resized(640, 480)};
  db::Bunch bunch{db::generate_bunch(db::Whorl::first, db::Epoch::first, 21)};
  Eigen::Isometry3d pose{db::default_bunch_pose(bunch, camera)};
};

TEST_F(Rendering, BunchIsDrawnWhereItsSilhouetteProjects) {
  const cv::Mat image = db::render_bunch(bunch, pose, camera);
  ASSERT_EQ(image.type(), CV_8UC3);
  ASSERT_EQ(image.cols, 640);
  // Background is a smooth sky: anything differing from its row's first pixel is the bunch.
  cv::Mat drawn(image.rows, image.cols, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < image.rows; ++y) {
    const cv::Vec3b sky = image.at<cv::Vec3b>(y, 0);
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      if (cv::norm(cv::Vec3i(p) - cv::Vec3i(sky)) > 12) drawn.at<std::uint8_t>(y, x) = 255;
    }
  }
  const db::Silhouette sil = db::silhouette(bunch, pose);
  const cv::Mat mask = db::silhouette_mask(sil, camera, true);
  cv::Mat both;
  cv::Mat either;
  cv::bitwise_and(drawn, mask, both);
  cv::bitwise_or(drawn, mask, either);
  const double iou = cv::countNonZero(both) / static_cast<double>(cv::countNonZero(either));
  EXPECT_GT(iou, 0.8);
  // The exact outline's rectangle encloses every projected fruitlet centre.
  const auto outline = db::silhouette_outline_points(sil, camera);
  const cv::RotatedRect rect = cv::minAreaRect(outline);
  std::vector<cv::Point2f> hull;
  cv::convexHull(outline, hull);
  for (const auto& f : sil.fruitlets) {
    const auto uv = camera.project(f.center_m);
    ASSERT_TRUE(uv.has_value());
    ASSERT_GE(
        cv::pointPolygonTest(
            hull, cv::Point2f(static_cast<float>(uv->x()), static_cast<float>(uv->y())), false),
        0);
  }
  // A 1st-epoch bunch hangs: its box is taller than wide.
  EXPECT_GT(std::max(rect.size.width, rect.size.height),
            1.5F * std::min(rect.size.width, rect.size.height));
}

TEST_F(Rendering, ShadedAndNothingBehindTheCamera) {
  const cv::Mat alone = db::render_bunch(bunch, pose, camera);
  // Fruitlets face the light: the brightest fruitlet pixel is brighter than the darkest.
  cv::Mat gray;
  cv::cvtColor(alone, gray, cv::COLOR_BGR2GRAY);
  double lo = 0;
  double hi = 0;
  cv::minMaxLoc(gray, &lo, &hi);
  EXPECT_GT(hi - lo, 80.0);
  // Moving the bunch behind the camera leaves only the sky.
  Eigen::Isometry3d behind = pose;
  behind.translation().x() = -3.0;
  const cv::Mat empty = db::render_bunch(bunch, behind, camera);
  for (int y = 0; y < empty.rows; y += 7) {
    const cv::Vec3b sky = empty.at<cv::Vec3b>(y, 0);
    for (int x = 0; x < empty.cols; x += 5) ASSERT_EQ(empty.at<cv::Vec3b>(y, x), sky);
  }
}

// Depth order: the clutter lies behind the bunch, so where the bunch's fruit projects, two
// different backgrounds give the same pixels.
TEST_F(Rendering, ClutterChangesBackgroundOnly) {
  db::RenderOptions clutter;
  clutter.clutter = true;
  clutter.clutter_seed = 3;
  const cv::Mat a = db::render_bunch(bunch, pose, camera, clutter);
  const cv::Mat b = db::render_bunch(bunch, pose, camera, clutter);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);  // seeded
  clutter.clutter_seed = 4;
  const cv::Mat c = db::render_bunch(bunch, pose, camera, clutter);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
  // Over the bunch's own fruitlet centres the two cluttered renders agree (the bunch is in front).
  int same = 0;
  int total = 0;
  for (const auto& f : db::silhouette(bunch, pose).fruitlets) {
    const auto uv = camera.project(f.center_m);
    const int x = static_cast<int>(std::lround(uv->x()));
    const int y = static_cast<int>(std::lround(uv->y()));
    if (x < 0 || y < 0 || x >= a.cols || y >= a.rows) continue;
    ++total;
    same += a.at<cv::Vec3b>(y, x) == c.at<cv::Vec3b>(y, x) ? 1 : 0;
  }
  EXPECT_GT(same, 0.95 * total);
}

TEST(Sonar, UniformTenPercentLoadError) {
  const db::Bunch bunch = db::generate_bunch(db::Whorl::first, db::Epoch::first, 2);
  const db::PinholeCamera camera;
  const auto pose = db::default_bunch_pose(bunch, camera);
  const db::SonarConfig config = db::default_sonar_config();
  db::Engine engine(99);
  const int n = 20000;
  double sum = 0.0;
  double lo = 1.0;
  double hi = -1.0;
  for (int i = 0; i < n; ++i) {
    const auto r = db::read_sonar(bunch, pose, config, engine);
    const double rel = r.fruitlet_load_estimate / r.true_fruitlet_load - 1.0;
    ASSERT_LE(std::abs(rel), 0.1 + 1e-12);
    ASSERT_LE(std::abs(r.range_m - r.true_range_m), config.range_error_m + 1e-12);
    sum += rel;
    lo = std::min(lo, rel);
    hi = std::max(hi, rel);
  }
  // Uniform on [-0.1, 0.1]: mean 0 (sd 0.0577), extremes near the bounds.
  EXPECT_NEAR(sum / n, 0.0, 4.0 * 0.0577 / std::sqrt(n));
  EXPECT_LT(lo, -0.099);
  EXPECT_GT(hi, 0.099);
  const auto first = db::read_sonar(bunch, pose, config, engine);
  EXPECT_EQ(first.true_fruitlet_load, db::fruitlet_load(bunch));
  EXPECT_NEAR(first.true_range_m, 1.6, 0.5);
  db::Engine e1(5);
  db::Engine e2(5);
  EXPECT_EQ(db::read_sonar(bunch, pose, config, e1).fruitlet_load_estimate,
            db::read_sonar(bunch, pose, config, e2).fruitlet_load_estimate);
}
