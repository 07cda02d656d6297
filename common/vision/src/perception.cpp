// One frame to task parameters: segmentation, rectangle, bundling point, scale, quality flags.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "datethin/vision/perception.hpp"
#include "datethin/vision/row_scan.hpp"

namespace datethin::vision {
namespace {

// The hull of a set of pixels is the hull of each row's outermost two: at most 2 x rows points.
std::vector<cv::Point2f> row_extremes(const cv::Mat& mask, const cv::Rect& bounds) {
  std::vector<cv::Point2f> points;
  points.reserve(static_cast<std::size_t>(2 * bounds.height));
  for (int y = bounds.y; y < bounds.y + bounds.height; ++y) {
    const auto* m = mask.ptr<std::uint8_t>(y);
    const int lo = first_nonzero(m, bounds.x, bounds.x + bounds.width);
    if (lo < 0) continue;
    const int hi = last_nonzero(m, lo, bounds.x + bounds.width);
    points.emplace_back(static_cast<float>(lo), static_cast<float>(y));
    if (hi != lo) points.emplace_back(static_cast<float>(hi), static_cast<float>(y));
  }
  return points;
}

struct BundlingPoint {
  Eigen::Vector2d px;
  bool from_rachis;
};

// Where the spikelets leave the rachis. The viewed rachis is a band of rachis-coloured pixels;
// walking along its axis from its free end toward the spikelets, the bundling point is where
// spikelet pixels start to outnumber rachis pixels inside the band (the strands leave the ring
// there and cover the hidden cone below it).
std::optional<Eigen::Vector2d> bundling_point_on_rachis(const Segmentation& seg, const Eigen::Vector2d& spikelet_centroid) {
  constexpr int min_rachis_pixels = 20;
  if (seg.rachis_pixels < min_rachis_pixels) return std::nullopt;
  std::vector<Eigen::Vector2d> rachis;
  rachis.reserve(static_cast<std::size_t>(seg.rachis_pixels));
  const cv::Rect& b = seg.bounds;
  for (int y = b.y; y < b.y + b.height; ++y) {
    const auto* r = seg.rachis.ptr<std::uint8_t>(y);
    const int lo = first_nonzero(r, b.x, b.x + b.width);
    if (lo < 0) continue;
    const int hi = last_nonzero(r, lo, b.x + b.width);
    for (int x = lo; x <= hi; ++x) {
      if (r[x] != 0) rachis.emplace_back(x, y);
    }
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : rachis) mean += p;
  mean /= static_cast<double>(rachis.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : rachis) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Vector2d axis = eig.eigenvectors().col(1);  // largest eigenvalue last
  if (axis.dot(spikelet_centroid - mean) < 0.0) axis = -axis;  // toward the spikelets
  const Eigen::Vector2d normal(-axis.y(), axis.x());

  std::vector<double> along(rachis.size());
  std::vector<double> across(rachis.size());
  for (std::size_t i = 0; i < rachis.size(); ++i) {
    along[i] = (rachis[i] - mean).dot(axis);
    across[i] = std::abs((rachis[i] - mean).dot(normal));
  }
  std::vector<double> sorted = across;
  const auto q = sorted.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(sorted.size() - 1));
  std::nth_element(sorted.begin(), q, sorted.end());
  const double half_width = std::max(1.5, *q);
  const auto [min_it, max_it] = std::minmax_element(along.begin(), along.end());
  const int s0 = static_cast<int>(std::floor(*min_it));
  const int s1 = static_cast<int>(std::ceil(*max_it)) + 2;
  const auto bins = static_cast<std::size_t>(s1 - s0 + 1);
  std::vector<int> r_count(bins, 0);
  std::vector<int> s_count(bins, 0);
  std::vector<double> r_offset(bins, 0.0);
  for (std::size_t i = 0; i < rachis.size(); ++i) {
    if (across[i] > half_width) continue;
    const auto bin = static_cast<std::size_t>(std::lround(along[i]) - s0);
    ++r_count[bin];
    r_offset[bin] += (rachis[i] - mean).dot(normal);
  }
  // Only the band's bounding box can hold pixels inside the band: the box of its four corners,
  // a pixel wider each way for rounding.
  cv::Rect band_box;
  {
    double x_lo = 1e300;
    double x_hi = -1e300;
    double y_lo = 1e300;
    double y_hi = -1e300;
    for (const double a : {static_cast<double>(s0), static_cast<double>(s1)}) {
      for (const double c : {-half_width, half_width}) {
        const Eigen::Vector2d corner = mean + a * axis + c * normal;
        x_lo = std::min(x_lo, corner.x());
        x_hi = std::max(x_hi, corner.x());
        y_lo = std::min(y_lo, corner.y());
        y_hi = std::max(y_hi, corner.y());
      }
    }
    const int x0 = static_cast<int>(std::floor(x_lo)) - 1;
    const int y0 = static_cast<int>(std::floor(y_lo)) - 1;
    band_box = cv::Rect(x0, y0, static_cast<int>(std::ceil(x_hi)) + 2 - x0, static_cast<int>(std::ceil(y_hi)) + 2 - y0) & b;
  }
  for (int y = band_box.y; y < band_box.y + band_box.height; ++y) {
    const auto* s = seg.spikelets.ptr<std::uint8_t>(y);
    for (int x = band_box.x; x < band_box.x + band_box.width; ++x) {
      if (s[x] == 0) continue;
      const Eigen::Vector2d d = Eigen::Vector2d(x, y) - mean;
      const double a = d.dot(axis);
      if (a < s0 || a > s1 || std::abs(d.dot(normal)) > half_width) continue;
      ++s_count[static_cast<std::size_t>(std::lround(a) - s0)];
    }
  }
  // A window of a few pixels, so one strand crossing the band does not end the rachis.
  constexpr std::size_t window = 5;
  std::size_t first_rachis = bins;
  for (std::size_t i = 0; i < bins; ++i) {
    if (r_count[i] > s_count[i]) {
      first_rachis = i;
      break;
    }
  }
  if (first_rachis == bins) return std::nullopt;
  std::size_t crossing = bins - 1;
  for (std::size_t i = first_rachis; i + window <= bins; ++i) {
    int r = 0;
    int s = 0;
    for (std::size_t j = i; j < i + window; ++j) {
      r += r_count[j];
      s += s_count[j];
    }
    if (s > r) {
      crossing = i + window / 2;
      break;
    }
  }
  // Lateral position: the band's centre just above the crossing.
  double offset = 0.0;
  int count = 0;
  for (std::size_t j = crossing > 10 ? crossing - 10 : 0; j < crossing; ++j) {
    offset += r_offset[j];
    count += r_count[j];
  }
  if (count > 0) offset /= count;
  return mean + axis * (static_cast<double>(crossing) + s0) + normal * offset;
}

}  // namespace

PerceptionResult perceive(const PerceptionInput& input, const PerceptionParams& params) {
  PerceptionResult out;
  const CameraIntrinsics& k = input.intrinsics;
  out.segmentation = segment_spikelets(input.bgr, input.grey, params.segmentation);
  const Segmentation& seg = out.segmentation;
  out.spikelet_pixels = seg.spikelet_pixels;
  const double image_pixels = static_cast<double>(input.bgr.rows) * input.bgr.cols;
  const double min_pixels = std::max<double>(params.min_spikelet_pixels, params.min_spikelet_fraction * image_pixels);
  if (seg.spikelet_pixels < min_pixels) out.quality_flags |= quality::few_spikelet_pixels;
  if (seg.spikelet_pixels == 0) return out;

  const std::vector<cv::Point2f> points = row_extremes(seg.spikelets, seg.bounds);
  out.rectangle = measure_rectangle(points, k, 0.5);
  out.spikelet_angle_deg = out.rectangle.angle_deg;
  out.found = true;

  // Border: spikelet pixels touching the frame mean the bunch continues outside it. The rachis
  // leaving the top of the frame is normal and does not count.
  int x_lo = input.bgr.cols;
  int x_hi = -1;
  int y_lo = input.bgr.rows;
  int y_hi = -1;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : points) {
    x_lo = std::min(x_lo, static_cast<int>(p.x));
    x_hi = std::max(x_hi, static_cast<int>(p.x));
    y_lo = std::min(y_lo, static_cast<int>(p.y));
    y_hi = std::max(y_hi, static_cast<int>(p.y));
    centroid += Eigen::Vector2d(p.x, p.y);
  }
  centroid /= static_cast<double>(points.size());
  const int m = params.border_margin_px;
  if (x_lo < m || y_lo < m || x_hi >= input.bgr.cols - m || y_hi >= input.bgr.rows - m) {
    out.quality_flags |= quality::cut_by_border;
  }

  if (const auto bp = bundling_point_on_rachis(seg, centroid)) {
    out.bundling_point_px = *bp;
    out.bundling_point_from_rachis = true;
  } else {
    // No rachis seen: the middle of the rectangle's upper short side, where a broom-shaped bunch's
    // spikelets converge.
    const auto& r = out.rectangle;
    const cv::Point2f c = r.rect.center;
    const Eigen::Vector2d top = Eigen::Vector2d(c.x, c.y) - 0.5 * r.long_side_px * r.long_axis_down;
    const std::vector<cv::Point2f> ideal{cv::Point2f(static_cast<float>(top.x()), static_cast<float>(top.y()))};
    const auto image = from_ideal(ideal, k);
    out.bundling_point_px = Eigen::Vector2d(image[0].x, image[0].y);
  }

  if (!input.range) {
    out.quality_flags |= quality::no_sonar;
    return out;
  }
  const RangeMeasurement& range = *input.range;
  if (!std::isfinite(range.range_m) || range.range_m < range.min_plausible_m || range.range_m > range.max_plausible_m) {
    out.quality_flags |= quality::range_implausible;
  }
  const std::vector<cv::Point2f> bp_image{
      cv::Point2f(static_cast<float>(out.bundling_point_px.x()), static_cast<float>(out.bundling_point_px.y()))};
  const cv::Point2f bp_ideal = to_ideal(bp_image, k)[0];
  const Eigen::Vector2d ideal(bp_ideal.x, bp_ideal.y);
  std::optional<Eigen::Vector3d> point = point_on_ray_at_range(ideal, k, input.base_T_camera, range);
  if (!point) {
    // The ray misses the range sphere: the sensor and camera disagree. Keep the range along the
    // ray as the best guess and say it is not to be trusted.
    out.quality_flags |= quality::range_implausible;
    if (!std::isfinite(range.range_m) || range.range_m <= 0.0) return out;
    const Eigen::Vector3d ray =
        Eigen::Vector3d((ideal.x() - k.cx_px) / k.fx_px, (ideal.y() - k.cy_px) / k.fx_px, 1.0).normalized();
    point = input.base_T_camera * (range.range_m * ray);
  }
  out.bundling_point_base_m = *point;
  out.bundling_depth_m = (input.base_T_camera.inverse(Eigen::Isometry) * *point).z();
  out.cm_per_px = pixels_to_cm(1.0, out.bundling_depth_m, k);
  out.spikelet_length_cm = out.rectangle.long_side_px * out.cm_per_px;
  out.spikelet_width_cm = out.rectangle.short_side_px * out.cm_per_px;
  return out;
}

}  // namespace datethin::vision
