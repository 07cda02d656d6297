// Minimum-area rectangle in the ideal image, AS, and the pixel-to-cm scale.
#include <cmath>
#include <numbers>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "datethin/vision/perception.hpp"

namespace datethin::vision {
namespace {

cv::Matx33d camera_matrix(const CameraIntrinsics& k) {
  return {k.fx_px, 0.0, k.cx_px, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 1.0};
}

}  // namespace

std::vector<cv::Point2f> to_ideal(std::span<const cv::Point2f> image_points,
                                  const CameraIntrinsics& k) {
  std::vector<cv::Point2f> out(image_points.begin(), image_points.end());
  if (out.empty()) return out;
  if (k.has_distortion()) {
    std::vector<cv::Point2f> normalised;
    cv::undistortPoints(out, normalised, camera_matrix(k), k.distortion);
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = cv::Point2f(static_cast<float>(k.cx_px + k.fx_px * double(normalised[i].x)),
                           static_cast<float>(k.cy_px + k.fx_px * double(normalised[i].y)));
    }
    return out;
  }
  if (k.fx_px != k.fy_px) {
    const double s = k.fx_px / k.fy_px;
    for (auto& p : out) p.y = static_cast<float>(k.cy_px + (double(p.y) - k.cy_px) * s);
  }
  return out;
}

std::vector<cv::Point2f> from_ideal(std::span<const cv::Point2f> ideal_points,
                                    const CameraIntrinsics& k) {
  std::vector<cv::Point2f> out(ideal_points.begin(), ideal_points.end());
  if (out.empty()) return out;
  if (k.has_distortion()) {
    std::vector<cv::Point3f> rays;
    rays.reserve(out.size());
    for (const auto& p : out) {
      rays.emplace_back(static_cast<float>((double(p.x) - k.cx_px) / k.fx_px),
                        static_cast<float>((double(p.y) - k.cy_px) / k.fx_px), 1.0F);
    }
    cv::projectPoints(rays, cv::Vec3d::zeros(), cv::Vec3d::zeros(), camera_matrix(k), k.distortion,
                      out);
    return out;
  }
  if (k.fx_px != k.fy_px) {
    const double s = k.fy_px / k.fx_px;
    for (auto& p : out) p.y = static_cast<float>(k.cy_px + (double(p.y) - k.cy_px) * s);
  }
  return out;
}

double angle_from_vertical_deg(const Eigen::Vector2d& direction) {
  // Point the line upward (image y down); a horizontal line points right, giving +90, so the
  // range is (-90, 90].
  Eigen::Vector2d up = direction;
  if (up.y() > 0.0 || (up.y() == 0.0 && up.x() < 0.0)) up = -up;
  return std::atan2(up.x(), -up.y()) * 180.0 / std::numbers::pi;
}

double angle_difference_deg(double a_deg, double b_deg) {
  double d = std::fmod(a_deg - b_deg, 180.0);
  if (d <= -90.0) d += 180.0;
  if (d > 90.0) d -= 180.0;
  return d;
}

double axis_angle_deg(const Eigen::Vector2d& axis_down) {
  return std::atan2(-axis_down.x(), axis_down.y()) * 180.0 / std::numbers::pi;
}

bool axis_above_horizontal(const Eigen::Vector2d& axis_down) {
  const double a = axis_angle_deg(axis_down);
  return a <= -90.0 || a > 90.0;
}

std::optional<Eigen::Vector2d> spikelet_axis(const Eigen::Vector2d& bundling_point_ideal,
                                             const Eigen::Vector2d& silhouette_centroid_ideal) {
  const Eigen::Vector2d d = silhouette_centroid_ideal - bundling_point_ideal;
  const double n = d.norm();
  if (!(n > 1e-9)) return std::nullopt;
  return Eigen::Vector2d(d / n);
}

namespace {

PixelRectangle box_along(std::span<const cv::Point2f> ideal, const CameraIntrinsics& k,
                         const Eigen::Vector2d& axis, double point_radius_px) {
  PixelRectangle out;
  out.axis_down = axis;
  const Eigen::Vector2d across(-axis.y(), axis.x());
  double a_lo = 1e300, a_hi = -1e300, c_lo = 1e300, c_hi = -1e300;
  for (const auto& p : ideal) {
    const Eigen::Vector2d q(p.x, p.y);
    const double a = q.dot(axis);
    const double c = q.dot(across);
    a_lo = std::min(a_lo, a);
    a_hi = std::max(a_hi, a);
    c_lo = std::min(c_lo, c);
    c_hi = std::max(c_hi, c);
  }
  out.along_axis_px = a_hi - a_lo + 2.0 * point_radius_px;
  out.across_axis_px = c_hi - c_lo + 2.0 * point_radius_px;
  const Eigen::Vector2d centre = 0.5 * (a_lo + a_hi) * axis + 0.5 * (c_lo + c_hi) * across;
  out.angle_deg =
      axis_above_horizontal(axis) ? angle_from_vertical_deg(axis) : axis_angle_deg(axis);
  // OpenCV's angle is the width side's angle from the image x axis: width across, height along.
  out.rect = cv::RotatedRect(
      cv::Point2f(static_cast<float>(centre.x()), static_cast<float>(centre.y())),
      cv::Size2f(static_cast<float>(out.across_axis_px), static_cast<float>(out.along_axis_px)),
      static_cast<float>(std::atan2(across.y(), across.x()) * 180.0 / std::numbers::pi));
  std::array<cv::Point2f, 4> c{};
  const double ha = 0.5 * out.along_axis_px;
  const double hc = 0.5 * out.across_axis_px;
  int i = 0;
  for (const auto& [sa, sc] : {std::pair{-1.0, -1.0}, {-1.0, 1.0}, {1.0, 1.0}, {1.0, -1.0}}) {
    const Eigen::Vector2d p = centre + sa * ha * axis + sc * hc * across;
    c[static_cast<std::size_t>(i++)] =
        cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  const std::vector<cv::Point2f> back = from_ideal(c, k);
  std::copy(back.begin(), back.end(), out.corners_image.begin());
  return out;
}

}  // namespace

PixelRectangle measure_rectangle(std::span<const cv::Point2f> image_points,
                                 const CameraIntrinsics& k, double point_radius_px) {
  if (image_points.empty()) return {};
  const std::vector<cv::Point2f> ideal = to_ideal(image_points, k);
  const cv::RotatedRect rect = cv::minAreaRect(ideal);
  std::array<cv::Point2f, 4> c{};
  rect.points(c.data());
  const Eigen::Vector2d e1(c[1].x - c[0].x, c[1].y - c[0].y);
  const Eigen::Vector2d e2(c[2].x - c[1].x, c[2].y - c[1].y);
  Eigen::Vector2d along = (e1.norm() >= e2.norm() ? e1 : e2).normalized();
  if (along.y() < 0.0 || (along.y() == 0.0 && along.x() > 0.0)) along = -along;  // pointing down
  return box_along(ideal, k, along, point_radius_px);
}

PixelRectangle measure_along_axis(std::span<const cv::Point2f> image_points,
                                  const CameraIntrinsics& k, const Eigen::Vector2d& axis_down_ideal,
                                  double point_radius_px) {
  if (image_points.empty()) return {};
  const std::vector<cv::Point2f> ideal = to_ideal(image_points, k);
  return box_along(ideal, k, axis_down_ideal.normalized(), point_radius_px);
}

double pixels_to_cm(double pixels, double depth_m, const CameraIntrinsics& k) {
  return pixels * depth_m / k.fx_px * 100.0;
}

std::optional<Eigen::Vector3d> point_on_ray_at_range(const Eigen::Vector2d& ideal_px,
                                                     const CameraIntrinsics& k,
                                                     const Eigen::Isometry3d& base_T_camera,
                                                     const RangeMeasurement& range) {
  if (!std::isfinite(range.range_m) || range.range_m <= 0.0 ||
      !range.sensor_position_base_m.allFinite()) {
    return std::nullopt;
  }
  const Eigen::Vector3d ray_camera =
      Eigen::Vector3d((ideal_px.x() - k.cx_px) / k.fx_px, (ideal_px.y() - k.cy_px) / k.fx_px, 1.0)
          .normalized();
  const Eigen::Vector3d origin = base_T_camera.translation();
  const Eigen::Vector3d dir = base_T_camera.linear() * ray_camera;
  const Eigen::Vector3d from_sensor = origin - range.sensor_position_base_m;
  // |origin + t dir - sensor| = range, with |dir| = 1.
  const double b = dir.dot(from_sensor);
  const double c = from_sensor.squaredNorm() - range.range_m * range.range_m;
  const double disc = b * b - c;
  if (disc < 0.0) return std::nullopt;
  const double t = -b + std::sqrt(disc);
  if (t <= 0.0) return std::nullopt;
  return origin + t * dir;
}

}  // namespace datethin::vision
