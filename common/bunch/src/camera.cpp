#include "datethin/bunch/camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace datethin::bunch {

Eigen::Isometry3d default_camera_pose() {
  Eigen::Matrix3d r;
  // Columns: camera x (image right) = base -y, camera y (image down) = base -z, optical axis = base
  // +x.
  r << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = Eigen::Vector3d(0.0, 0.0, 1.2);
  return pose;
}

Eigen::Isometry3d arm_mounted_camera_pose(const Eigen::Isometry3d& base_T_tool,
                                          const Eigen::Isometry3d& tool_T_camera) {
  return base_T_tool * tool_T_camera;
}

PinholeCamera PinholeCamera::resized(int width, int height) const {
  PinholeCamera out = *this;
  const double sx = static_cast<double>(width) / width_px;
  const double sy = static_cast<double>(height) / height_px;
  out.width_px = width;
  out.height_px = height;
  out.fx_px = fx_px * sx;
  out.fy_px = fy_px * sy;
  out.cx_px = (cx_px + 0.5) * sx - 0.5;
  out.cy_px = (cy_px + 0.5) * sy - 0.5;
  return out;
}

Eigen::Vector3d PinholeCamera::to_camera(const Eigen::Vector3d& point_base_m) const {
  return base_T_camera.inverse(Eigen::Isometry) * point_base_m;
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& point_base_m) const {
  const Eigen::Vector3d c = to_camera(point_base_m);
  if (c.z() <= 1e-6) return std::nullopt;
  return Eigen::Vector2d(fx_px * c.x() / c.z() + cx_px, fy_px * c.y() / c.z() + cy_px);
}

Eigen::Isometry3d default_bunch_pose(const Bunch& bunch, const PinholeCamera& camera,
                                     double distance_m) {
  Eigen::Vector3d low = Eigen::Vector3d::Zero();
  Eigen::Vector3d high = Eigen::Vector3d::Zero();
  const auto extend = [&](const Eigen::Vector3d& p) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  };
  extend(bunch.rachis.viewed_length_cm * bunch.rachis.axis());
  for (const auto& s : bunch.spikelets) {
    for (std::size_t i = 0; i < s.curve_cm.size(); i += 10) extend(s.curve_cm[i]);
    extend(s.curve_cm.back());
  }
  const Eigen::Vector3d centre_m = 0.005 * (low + high);
  const Eigen::Vector3d optical_axis = camera.base_T_camera.linear().col(2);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = camera.base_T_camera.translation() + distance_m * optical_axis - centre_m;
  return pose;
}

namespace {

// Circle of tangency of a sphere seen from the origin (camera frame): centre c', radius r'.
template <typename Sink>
void sphere_outline(const Eigen::Vector3d& centre_cam, double radius, const PinholeCamera& camera,
                    int samples, Sink&& sink) {
  const double d2 = centre_cam.squaredNorm();
  if (d2 <= radius * radius) return;
  const double k = 1.0 - radius * radius / d2;
  const Eigen::Vector3d c = centre_cam * k;
  const double r = radius * std::sqrt(k);
  const Eigen::Vector3d axis = centre_cam / std::sqrt(d2);
  Eigen::Vector3d e1 = axis.unitOrthogonal();
  const Eigen::Vector3d e2 = axis.cross(e1);
  for (int i = 0; i < samples; ++i) {
    const double a = 2.0 * std::numbers::pi * i / samples;
    const Eigen::Vector3d p = c + r * (std::cos(a) * e1 + std::sin(a) * e2);
    if (p.z() <= 1e-6) continue;
    sink(cv::Point2f(static_cast<float>(camera.fx_px * p.x() / p.z() + camera.cx_px),
                     static_cast<float>(camera.fy_px * p.y() / p.z() + camera.cy_px)));
  }
}

}  // namespace

std::vector<cv::Point2f> silhouette_outline_points(const Silhouette& silhouette,
                                                   const PinholeCamera& camera, int samples,
                                                   bool include_rachis) {
  std::vector<cv::Point2f> points;
  const Eigen::Isometry3d camera_T_base = camera.base_T_camera.inverse(Eigen::Isometry);
  const auto sink = [&](const cv::Point2f& p) { points.push_back(p); };
  const auto add_tube = [&](const Tube& tube) {
    for (const auto& p : tube.points_m)
      sphere_outline(camera_T_base * p, tube.radius_m, camera, samples, sink);
  };
  for (const auto& tube : silhouette.spikelets) add_tube(tube);
  for (const auto& s : silhouette.fruitlets)
    sphere_outline(camera_T_base * s.center_m, s.radius_m, camera, samples, sink);
  if (include_rachis && silhouette.rachis.points_m.size() >= 2) {
    // Dense spheres along the rachis axis so their hull covers the tube.
    const Eigen::Vector3d a = silhouette.rachis.points_m.front();
    const Eigen::Vector3d b = silhouette.rachis.points_m.back();
    const int steps =
        std::max(2, static_cast<int>((b - a).norm() / std::max(silhouette.rachis.radius_m, 1e-3)));
    for (int i = 0; i <= steps; ++i) {
      sphere_outline(camera_T_base * (a + (b - a) * (static_cast<double>(i) / steps)),
                     silhouette.rachis.radius_m, camera, samples, sink);
    }
  }
  return points;
}

cv::Mat silhouette_mask(const Silhouette& silhouette, const PinholeCamera& camera,
                        bool include_rachis) {
  cv::Mat mask(camera.height_px, camera.width_px, CV_8UC1, cv::Scalar(0));
  const Eigen::Isometry3d camera_T_base = camera.base_T_camera.inverse(Eigen::Isometry);
  std::vector<cv::Point> polygon;
  constexpr int samples = 12;
  const auto fill_sphere = [&](const Eigen::Vector3d& centre_base, double radius) {
    polygon.clear();
    sphere_outline(camera_T_base * centre_base, radius, camera, samples, [&](const cv::Point2f& p) {
      polygon.emplace_back(static_cast<int>(std::lround(p.x * 16.0F)),
                           static_cast<int>(std::lround(p.y * 16.0F)));
    });
    if (polygon.size() >= 3) cv::fillConvexPoly(mask, polygon, cv::Scalar(255), cv::LINE_8, 4);
  };
  const auto fill_tube = [&](const Tube& tube) {
    // Consecutive sphere outlines joined by their convex hull cover the swept tube.
    std::vector<cv::Point2f> pair;
    for (std::size_t i = 0; i + 1 < tube.points_m.size(); ++i) {
      pair.clear();
      const auto sink = [&](const cv::Point2f& p) { pair.push_back(p); };
      sphere_outline(camera_T_base * tube.points_m[i], tube.radius_m, camera, 8, sink);
      sphere_outline(camera_T_base * tube.points_m[i + 1], tube.radius_m, camera, 8, sink);
      if (pair.size() < 3) continue;
      std::vector<cv::Point2f> hull;
      cv::convexHull(pair, hull);
      polygon.clear();
      for (const auto& p : hull) {
        polygon.emplace_back(static_cast<int>(std::lround(p.x * 16.0F)),
                             static_cast<int>(std::lround(p.y * 16.0F)));
      }
      cv::fillConvexPoly(mask, polygon, cv::Scalar(255), cv::LINE_8, 4);
    }
  };
  for (const auto& tube : silhouette.spikelets) fill_tube(tube);
  for (const auto& s : silhouette.fruitlets) fill_sphere(s.center_m, s.radius_m);
  if (include_rachis) fill_tube(silhouette.rachis);
  return mask;
}

ReferenceAxis reference_spikelet_axis(const Silhouette& silhouette,
                                      const Eigen::Isometry3d& base_T_bunch,
                                      const PinholeCamera& camera) {
  ReferenceAxis out;
  const auto bp = camera.project(base_T_bunch.translation());
  if (!bp) return out;
  out.bundling_point_px = *bp;
  const cv::Mat mask = silhouette_mask(silhouette, camera);
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 <= 0.0) return out;
  out.silhouette_centroid_px = Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);
  const double y_scale = camera.fx_px / camera.fy_px;
  const Eigen::Vector2d d = out.silhouette_centroid_px - out.bundling_point_px;
  const Eigen::Vector2d ideal(d.x(), d.y() * y_scale);
  if (!(ideal.norm() > 1e-9)) return out;
  out.direction_ideal = ideal.normalized();
  // Image x and y are the camera frame's x and y: the frontal plane's direction.
  out.direction_base = (camera.base_T_camera.linear() *
                        Eigen::Vector3d(out.direction_ideal.x(), out.direction_ideal.y(), 0.0))
                           .normalized();
  return out;
}

AxialTruth axial_truth(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                       const PinholeCamera& camera) {
  AxialTruth out;
  out.axis = reference_spikelet_axis(silhouette(bunch, base_T_bunch), base_T_bunch, camera);
  const Eigen::Vector3d axis_bunch = base_T_bunch.linear().transpose() * out.axis.direction_base;
  out.remaining_length_cm = remaining_length_cm(bunch, axis_bunch);
  out.first_fruitlet_distance_cm = first_fruitlet_distance_cm(bunch, axis_bunch);
  out.target_fruits_left = target_fruits_left(bunch, base_T_bunch, out.axis.direction_base);
  return out;
}

}  // namespace datethin::bunch
