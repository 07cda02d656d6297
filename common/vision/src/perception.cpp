// One frame to task parameters: segmentation, rectangle, bundling point, scale, quality flags.
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "colour_classes.hpp"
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

// The lit centres of the bunch's fruitlets (ColourModel::fruit_lit_saturation_min): in each row,
// the gaps in the spikelet mask no longer than lit_fruit_gap_fraction that touch a fruit pixel,
// where their pixels are lit-fruit-coloured. A highlight is a hole inside a fruitlet, so every row
// through it finds such a gap; clutter's paler fruit beyond the bunch's outline lies in no gap of
// it.
void add_lit_fruit(const cv::Mat& bgr, const ColourModel& colour, Segmentation& seg) {
  if (seg.fruitlet_pixels == 0 || seg.fruitlets.empty()) return;
  const int longest_gap =
      static_cast<int>(std::lround(colour.lit_fruit_gap_fraction * std::min(bgr.cols, bgr.rows)));
  if (longest_gap < 1) return;
  const cv::Rect& b = seg.bounds;
  colour::Bands lit = colour::bands_of(colour);
  lit.fruit_s = static_cast<float>(colour.fruit_lit_saturation_min);
  lit.strand_s = lit.rachis_s = 2.0F;  // no saturation reaches these: only the fruit band is tested
  lit.any_s = lit.fruit_s;
  int count = 0;
  for (int y = b.y; y < b.y + b.height; ++y) {
    auto* m = seg.spikelets.ptr<std::uint8_t>(y);
    auto* f =
        seg.fruitlets.ptr<std::uint8_t>(y - b.y) - b.x;  // the fruitlet mask covers the bounds
    const auto* r = seg.rachis.ptr<std::uint8_t>(y);
    const auto* px = bgr.ptr<std::uint8_t>(y);
    const int lo = first_nonzero(m, b.x, b.x + b.width);
    if (lo < 0) continue;
    const int hi = last_nonzero(m, lo, b.x + b.width) + 1;
    for (int x = lo; x < hi;) {
      const int g0 = first_zero(m, x, hi);
      if (g0 < 0) break;
      const int g1 = first_nonzero(m, g0, hi);  // hi - 1 is in the mask: there is one
      if (g1 - g0 <= longest_gap && (f[g0 - 1] != 0 || f[g1] != 0)) {
        for (int g = g0; g < g1; ++g) {
          if (r[g] != 0 ||
              colour::classify(px[3 * g], px[3 * g + 1], px[3 * g + 2], lit) != colour::fruit)
            continue;
          m[g] = 255;
          f[g] = 255;
          ++count;
        }
      }
      x = g1;
    }
  }
  seg.fruitlet_pixels += count;
  seg.spikelet_pixels += count;
}

struct BundlingPoint {
  Eigen::Vector2d px;
  bool from_rachis;
};

// Where the spikelets leave the rachis. The viewed rachis is a band of rachis-coloured pixels;
// walking along its axis from its free end toward the spikelets, the bundling point is where
// spikelet pixels start to outnumber rachis pixels inside the band (the strands leave the ring
// there and cover the hidden cone below it).
// The highest spikelet pixel along the band marks the bundling point better where strands rise
// from the ring before they fall (arched bunches, which cover the band well above the ring): the
// ring lies a calibrated distance below it (ContextCalibration).
struct RachisReading {
  Eigen::Vector2d crossing_px;  ///< spikelet pixels start to outnumber rachis pixels here
  Eigen::Vector2d
      highest_spikelet_px;  ///< the band's centre line level with the highest spikelet pixel
  Eigen::Vector2d toward_spikelets;  ///< unit, along the rachis band
};

std::vector<Eigen::Vector2d> rachis_pixels(const Segmentation& seg) {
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
  return rachis;
}

// The rachis band: its principal axis through the pixels' mean, and per pixel the position along
// the axis and the distance across it.
struct RachisBand {
  Eigen::Vector2d mean;
  Eigen::Vector2d axis;  ///< unit, toward the spikelets
  Eigen::Vector2d normal;
  std::vector<double> along_px;
  std::vector<double> across_px;
  double half_width_px = 0.0;
  int s0 = 0;  ///< the first axial bin, in pixels from the mean
  int s1 = 0;  ///< the last axial bin
  [[nodiscard]] std::size_t bins() const { return static_cast<std::size_t>(s1 - s0 + 1); }
};

RachisBand rachis_band(const std::vector<Eigen::Vector2d>& rachis,
                       const Eigen::Vector2d& spikelet_centroid) {
  RachisBand band;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : rachis) mean += p;
  mean /= static_cast<double>(rachis.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : rachis) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Vector2d axis = eig.eigenvectors().col(1);            // largest eigenvalue last
  if (axis.dot(spikelet_centroid - mean) < 0.0) axis = -axis;  // toward the spikelets
  const Eigen::Vector2d normal(-axis.y(), axis.x());

  std::vector<double> along(rachis.size());
  std::vector<double> across(rachis.size());
  for (std::size_t i = 0; i < rachis.size(); ++i) {
    along[i] = (rachis[i] - mean).dot(axis);
    across[i] = std::abs((rachis[i] - mean).dot(normal));
  }
  std::vector<double> sorted = across;
  const auto q =
      sorted.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(sorted.size() - 1));
  std::nth_element(sorted.begin(), q, sorted.end());
  band.half_width_px = std::max(1.5, *q);
  const auto [min_it, max_it] = std::minmax_element(along.begin(), along.end());
  band.s0 = static_cast<int>(std::floor(*min_it));
  band.s1 = static_cast<int>(std::ceil(*max_it)) + 2;
  band.mean = mean;
  band.axis = axis;
  band.normal = normal;
  band.along_px = std::move(along);
  band.across_px = std::move(across);
  return band;
}

// Only the band's bounding box can hold pixels inside the band: the box of its four corners,
// a pixel wider each way for rounding.
cv::Rect band_box(const RachisBand& band, const cv::Rect& bounds) {
  double x_lo = 1e300;
  double x_hi = -1e300;
  double y_lo = 1e300;
  double y_hi = -1e300;
  for (const double a : {static_cast<double>(band.s0), static_cast<double>(band.s1)}) {
    for (const double c : {-band.half_width_px, band.half_width_px}) {
      const Eigen::Vector2d corner = band.mean + a * band.axis + c * band.normal;
      x_lo = std::min(x_lo, corner.x());
      x_hi = std::max(x_hi, corner.x());
      y_lo = std::min(y_lo, corner.y());
      y_hi = std::max(y_hi, corner.y());
    }
  }
  const int x0 = static_cast<int>(std::floor(x_lo)) - 1;
  const int y0 = static_cast<int>(std::floor(y_lo)) - 1;
  return cv::Rect(x0, y0, static_cast<int>(std::ceil(x_hi)) + 2 - x0,
                  static_cast<int>(std::ceil(y_hi)) + 2 - y0) &
         bounds;
}

// Spikelet pixels inside the band, per axial bin.
std::vector<int> spikelets_along_band(const Segmentation& seg, const RachisBand& band) {
  std::vector<int> s_count(band.bins(), 0);
  const cv::Rect box = band_box(band, seg.bounds);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const auto* s = seg.spikelets.ptr<std::uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (s[x] == 0) continue;
      const Eigen::Vector2d d = Eigen::Vector2d(x, y) - band.mean;
      const double a = d.dot(band.axis);
      if (a < band.s0 || a > band.s1 || std::abs(d.dot(band.normal)) > band.half_width_px) continue;
      ++s_count[static_cast<std::size_t>(std::lround(a) - band.s0)];
    }
  }
  return s_count;
}

// The bin where spikelet pixels start to outnumber rachis pixels, past the first bin of rachis.
std::optional<std::size_t> crossing_bin(const std::vector<int>& r_count,
                                        const std::vector<int>& s_count) {
  const std::size_t bins = r_count.size();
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
  return crossing;
}

std::optional<RachisReading> bundling_point_on_rachis(
    const Segmentation& seg, const Eigen::Vector2d& spikelet_centroid,
    std::span<const cv::Point2f> spikelet_row_extremes) {
  constexpr int min_rachis_pixels = 20;
  if (seg.rachis_pixels < min_rachis_pixels) return std::nullopt;
  const std::vector<Eigen::Vector2d> rachis = rachis_pixels(seg);
  const RachisBand band = rachis_band(rachis, spikelet_centroid);
  const Eigen::Vector2d& mean = band.mean;
  const Eigen::Vector2d& axis = band.axis;
  const Eigen::Vector2d& normal = band.normal;
  const std::size_t bins = band.bins();
  std::vector<int> r_count(bins, 0);
  std::vector<double> r_offset(bins, 0.0);
  for (std::size_t i = 0; i < rachis.size(); ++i) {
    if (band.across_px[i] > band.half_width_px) continue;
    const auto bin = static_cast<std::size_t>(std::lround(band.along_px[i]) - band.s0);
    ++r_count[bin];
    r_offset[bin] += (rachis[i] - mean).dot(normal);
  }
  const std::optional<std::size_t> crossing_at =
      crossing_bin(r_count, spikelets_along_band(seg, band));
  if (!crossing_at) return std::nullopt;
  const std::size_t crossing = *crossing_at;
  // Lateral position: the band's centre just above the crossing.
  double offset = 0.0;
  int count = 0;
  for (std::size_t j = crossing > 10 ? crossing - 10 : 0; j < crossing; ++j) {
    offset += r_offset[j];
    count += r_count[j];
  }
  if (count > 0) offset /= count;
  // Along the band, spikelet pixels are lowest at one end of their row: the row extremes suffice.
  double highest = 1e300;
  for (const auto& p : spikelet_row_extremes)
    highest = std::min(highest, (Eigen::Vector2d(p.x, p.y) - mean).dot(axis));
  return RachisReading{mean + axis * (static_cast<double>(crossing) + band.s0) + normal * offset,
                       mean + axis * highest + normal * offset, axis};
}

// Large bunches in the image (large frames) are sampled every second row and column in the passes
// below that need proportions only; up to 120,000 pixels of bunch (any bunch at 640x480) are read
// whole.
int sample_step(const cv::Rect& bounds) {
  return bounds.area() > 120000 ? 2 : 1;
}

// The area centroid of the spikelet mask, in image pixels (sampled rows, see sample_step).
Eigen::Vector2d mask_centroid(const cv::Mat& mask, const cv::Rect& bounds) {
  const int step = sample_step(bounds);
  long long count = 0;
  double sum_x = 0.0;
  double sum_y = 0.0;
  for (int y = bounds.y; y < bounds.y + bounds.height; y += step) {
    const auto* m = mask.ptr<std::uint8_t>(y);
    const int lo = first_nonzero(m, bounds.x, bounds.x + bounds.width);
    if (lo < 0) continue;
    const int hi = last_nonzero(m, lo, bounds.x + bounds.width);
    // Every pixel of the row, without branches (mask values are 0 or 255), so it vectorises.
    int row_count = 0;
    int row_x = 0;
    for (int x = lo; x <= hi; ++x) {
      const int in = m[x] >> 7;
      row_count += in;
      row_x += in * x;
    }
    count += row_count;
    sum_x += static_cast<double>(row_x);
    sum_y += static_cast<double>(row_count) * y;
  }
  if (count == 0) return {bounds.x + 0.5 * bounds.width, bounds.y + 0.5 * bounds.height};
  return {sum_x / static_cast<double>(count), sum_y / static_cast<double>(count)};
}

Eigen::Vector2d to_ideal(const Eigen::Vector2d& image_px, const CameraIntrinsics& k) {
  const std::vector<cv::Point2f> in{
      cv::Point2f(static_cast<float>(image_px.x()), static_cast<float>(image_px.y()))};
  const cv::Point2f out = to_ideal(in, k)[0];
  return {out.x, out.y};
}

// The dome below the highest spikelet pixel (BundlingPointFeatures), in ideal pixels turned into cm
// at the bundling point's scale; `down` is the band's unit direction toward the spikelets.
BundlingPointFeatures dome_features(const Segmentation& seg, const Eigen::Vector2d& top_ideal,
                                    const Eigen::Vector2d& down,
                                    const Eigen::Vector2d& centroid_ideal, double cm_per_px,
                                    const CameraIntrinsics& k) {
  std::array<double, kDomeSlices> lo;
  std::array<double, kDomeSlices> hi;
  std::array<long long, kDomeSlices> count{};
  lo.fill(1e300);
  hi.fill(-1e300);
  const Eigen::Vector2d normal(-down.y(), down.x());
  const double y_scale = k.fx_px / k.fy_px;
  const double reach_px = (kDomeSlices + 0.5) / cm_per_px;
  const double near_px = 0.5 / cm_per_px;
  const cv::Rect& b = seg.bounds;
  const int step = sample_step(b);
  for (int y = b.y; y < b.y + b.height; y += step) {
    const auto* m = seg.spikelets.ptr<std::uint8_t>(y);
    const int x_lo = first_nonzero(m, b.x, b.x + b.width);
    if (x_lo < 0) continue;
    const int x_hi = last_nonzero(m, x_lo, b.x + b.width);
    const double dy = k.cy_px + (y - k.cy_px) * y_scale - top_ideal.y();
    const double along0 = dy * down.y() - top_ideal.x() * down.x();
    const double across0 = dy * normal.y() - top_ideal.x() * normal.x();
    // Along the band is linear in x: the row's ends bound it.
    const double a_lo = along0 + x_lo * down.x();
    const double a_hi = along0 + x_hi * down.x();
    if (std::min(a_lo, a_hi) >= reach_px || std::max(a_lo, a_hi) < near_px) continue;
    for (int x = x_lo; x <= x_hi; x += step) {
      if (m[x] == 0) continue;
      const double a_cm = (along0 + x * down.x()) * cm_per_px;
      const long slice = std::lround(a_cm) - 1;
      if (slice < 0 || slice >= kDomeSlices) continue;
      const double c_cm = (across0 + x * normal.x()) * cm_per_px;
      const auto j = static_cast<std::size_t>(slice);
      lo[j] = std::min(lo[j], c_cm);
      hi[j] = std::max(hi[j], c_cm);
      ++count[j];
    }
  }
  BundlingPointFeatures f{};
  const double area_cm2 = static_cast<double>(step) * step * cm_per_px * cm_per_px * y_scale;
  for (std::size_t j = 0; j < static_cast<std::size_t>(kDomeSlices); ++j) {
    if (count[j] == 0) continue;
    f[j] = lo[j];
    f[kDomeSlices + j] = hi[j];
    f[2 * kDomeSlices + j] = static_cast<double>(count[j]) * area_cm2;
  }
  const Eigen::Vector2d to_centroid = centroid_ideal - top_ideal;
  f[3 * kDomeSlices] = to_centroid.dot(down) * cm_per_px;
  f[3 * kDomeSlices + 1] = to_centroid.dot(normal) * cm_per_px;
  f[3 * kDomeSlices + 2] = std::abs(axis_angle_deg(down));
  return f;
}

// Where the fruitlets start along the spikelets' axis, in ideal pixels from the bundling point:
// the first window of axial bins in which fruitlet pixels outnumber strand pixels. Pixels map to
// ideal coordinates by the y scale only (distortion is small near the bunch; docs/vision.md).
struct FirstFruitletReading {
  double crossing_px;
  FirstFruitletQuantiles quantiles_px;
};

std::optional<FirstFruitletReading> first_fruitlet_crossing_px(const Segmentation& seg,
                                                               const Eigen::Vector2d& bp_ideal,
                                                               const Eigen::Vector2d& axis,
                                                               const CameraIntrinsics& k,
                                                               double window_px) {
  if (seg.fruitlet_pixels == 0 || seg.fruitlets.empty()) return std::nullopt;
  const cv::Rect& b = seg.bounds;
  const double y_scale = k.fx_px / k.fy_px;
  // Axial bins of one ideal pixel from the bundling point to the far corner of the bounds.
  double reach = 0.0;
  for (const double x : {double(b.x), double(b.x + b.width)}) {
    for (const double y : {double(b.y), double(b.y + b.height)}) {
      reach = std::max(reach,
                       (Eigen::Vector2d(x, k.cy_px + (y - k.cy_px) * y_scale) - bp_ideal).norm());
    }
  }
  // A bundling point far from the bunch (a wrong range moves it) gives no reading, and no huge
  // bins.
  if (!(reach <= 2.0 * std::hypot(b.width, b.height) + 2.0)) return std::nullopt;
  const auto bins = static_cast<std::size_t>(reach) + 2;
  std::vector<int> strand(bins, 0);
  std::vector<int> fruit(bins, 0);
  // The ratio of the counts is what matters: a tall bunch is sampled (sample_step).
  const int step = sample_step(b);
  std::array<int*, 2> counts{strand.data(), fruit.data()};
  for (int y = b.y; y < b.y + b.height; y += step) {
    const auto* s = seg.spikelets.ptr<std::uint8_t>(y);
    const auto* f =
        seg.fruitlets.ptr<std::uint8_t>(y - b.y) - b.x;  // the fruitlet mask covers the bounds
    const int lo = first_nonzero(s, b.x, b.x + b.width);
    if (lo < 0) continue;
    const int hi = last_nonzero(s, lo, b.x + b.width);
    const double row_along =
        (k.cy_px + (y - k.cy_px) * y_scale - bp_ideal.y()) * axis.y() - bp_ideal.x() * axis.x();
    for (int x = lo; x <= hi; x += step) {
      if (s[x] == 0) continue;
      const double a = row_along + x * axis.x();
      if (a < 0.0) continue;
      ++counts[f[x] != 0 ? 1 : 0][static_cast<std::size_t>(a)];
    }
  }
  const auto w = static_cast<std::size_t>(std::max(1.0, window_px));
  if (bins <= w) return std::nullopt;
  long long s_sum = 0;
  long long f_sum = 0;
  for (std::size_t i = 0; i < w; ++i) {
    s_sum += strand[i];
    f_sum += fruit[i];
  }
  std::optional<double> crossing;
  for (std::size_t i = 0;; ++i) {
    if (f_sum > s_sum && f_sum > 0) {
      crossing = static_cast<double>(i) + 0.5 * static_cast<double>(w);
      break;
    }
    if (i + w >= bins) break;
    s_sum += strand[i + w] - strand[i];
    f_sum += fruit[i + w] - fruit[i];
  }
  if (!crossing) return std::nullopt;
  FirstFruitletReading reading{*crossing, {}};
  long long total = 0;
  for (const int n : fruit) total += n;
  long long below = 0;
  std::size_t q = 0;
  for (std::size_t i = 0; i < bins && q < kFirstFruitletQuantiles.size(); ++i) {
    below += fruit[i];
    while (q < kFirstFruitletQuantiles.size() &&
           static_cast<double>(below) >= kFirstFruitletQuantiles[q] * static_cast<double>(total)) {
      reading.quantiles_px[q++] = static_cast<double>(i) + 0.5;
    }
  }
  return reading;
}

}  // namespace

std::optional<std::size_t> calibration_index(std::optional<int> whorl, std::optional<int> epoch) {
  if (!whorl || !epoch || *whorl < 1 || *whorl > 3 || *epoch < 1 || *epoch > 3) return std::nullopt;
  return static_cast<std::size_t>((*whorl - 1) * 3 + (*epoch - 1));
}

namespace {

// Spikelet pixels touching the frame mean the bunch continues outside it. The rachis leaving the
// top of the frame is normal and does not count.
bool cut_by_border(std::span<const cv::Point2f> points, const cv::Mat& bgr, int margin_px) {
  int x_lo = bgr.cols;
  int x_hi = -1;
  int y_lo = bgr.rows;
  int y_hi = -1;
  for (const auto& p : points) {
    x_lo = std::min(x_lo, static_cast<int>(p.x));
    x_hi = std::max(x_hi, static_cast<int>(p.x));
    y_lo = std::min(y_lo, static_cast<int>(p.y));
    y_hi = std::max(y_hi, static_cast<int>(p.y));
  }
  const int m = margin_px;
  return x_lo < m || y_lo < m || x_hi >= bgr.cols - m || y_hi >= bgr.rows - m;
}

// No rachis seen: the middle of the minimum-area box's upper short side, where a broom-shaped
// bunch's spikelets converge.
Eigen::Vector2d bundling_point_of_box_px(const PixelRectangle& box, const CameraIntrinsics& k) {
  const cv::Point2f c = box.rect.center;
  const Eigen::Vector2d top = Eigen::Vector2d(c.x, c.y) - 0.5 * box.along_axis_px * box.axis_down;
  const std::vector<cv::Point2f> ideal{
      cv::Point2f(static_cast<float>(top.x()), static_cast<float>(top.y()))};
  const auto image = from_ideal(ideal, k);
  return Eigen::Vector2d(image[0].x, image[0].y);
}

// Flags a missing or implausible range; true when it can turn pixels into cm.
bool range_is_usable(const std::optional<RangeMeasurement>& range_reading,
                     std::uint32_t& quality_flags) {
  if (!range_reading) {
    quality_flags |= quality::kNoSonar;
    return false;
  }
  const RangeMeasurement& range = *range_reading;
  if (!std::isfinite(range.range_m) || range.range_m < range.min_plausible_m ||
      range.range_m > range.max_plausible_m) {
    quality_flags |= quality::kRangeImplausible;
  }
  return std::isfinite(range.range_m) && range.range_m > 0.0;
}

// The bundling point in the base frame at the measured range, its depth and the cm per pixel there.
void locate_bundling_point(const PerceptionInput& input, const Eigen::Vector2d& bp_ideal,
                           PerceptionResult& out) {
  const CameraIntrinsics& k = input.intrinsics;
  const RangeMeasurement& range = *input.range;
  std::optional<Eigen::Vector3d> point =
      point_on_ray_at_range(bp_ideal, k, input.base_T_camera, range);
  if (!point) {
    // The ray misses the range sphere: the sensor and camera disagree. Keep the range along the
    // ray as the best guess and say it is not to be trusted.
    out.quality_flags |= quality::kRangeImplausible;
    const Eigen::Vector3d ray =
        Eigen::Vector3d((bp_ideal.x() - k.cx_px) / k.fx_px, (bp_ideal.y() - k.cy_px) / k.fx_px, 1.0)
            .normalized();
    point = input.base_T_camera * (range.range_m * ray);
  }
  out.bundling_point_base_m = *point;
  out.bundling_depth_m = (input.base_T_camera.inverse(Eigen::Isometry) * *point).z();
  out.cm_per_px = pixels_to_cm(1.0, out.bundling_depth_m, k);
}

// The calibrated reading: the calibrated distance below the highest spikelet pixel, fixed or read
// from the dome. Moves the bundling point there; returns it in ideal pixels.
Eigen::Vector2d calibrated_bundling_point_ideal(const PerceptionInput& input,
                                                const RachisReading& rachis,
                                                const Eigen::Vector2d& centroid_ideal,
                                                const ContextCalibration& calibration,
                                                PerceptionResult& out) {
  const CameraIntrinsics& k = input.intrinsics;
  // The band's direction is the same in image and ideal pixels up to the y scale.
  Eigen::Vector2d along = rachis.toward_spikelets;
  along.y() *= k.fx_px / k.fy_px;
  along.normalize();
  const Eigen::Vector2d top = to_ideal(rachis.highest_spikelet_px, k);
  out.bundling_point_features =
      dome_features(out.segmentation, top, along, centroid_ideal, out.cm_per_px, k);
  const double shift_cm = std::inner_product(
      out.bundling_point_features.begin(), out.bundling_point_features.end(),
      calibration.bundling_point_weights.begin(), calibration.bundling_point_shift_cm);
  const Eigen::Vector2d bp_ideal = top + along * (shift_cm / out.cm_per_px);
  const std::vector<cv::Point2f> ideal{
      cv::Point2f(static_cast<float>(bp_ideal.x()), static_cast<float>(bp_ideal.y()))};
  const cv::Point2f image = from_ideal(ideal, k)[0];
  out.bundling_point_px = Eigen::Vector2d(image.x, image.y);
  return bp_ideal;
}

// Lengths in cm at the bundling point's scale, and the first fruitlet's calibrated distance.
void measure_in_cm(const std::optional<FirstFruitletReading>& fruit_px,
                   const ContextCalibration& calibration, PerceptionResult& out) {
  out.spikelet_length_cm = out.rectangle.along_axis_px * out.cm_per_px;
  out.spikelet_width_cm = out.rectangle.across_axis_px * out.cm_per_px;
  if (!fruit_px) return;
  out.first_fruitlet_crossing_cm = fruit_px->crossing_px * out.cm_per_px;
  out.first_fruitlet_distance_cm =
      calibration.first_fruitlet_scale * out.first_fruitlet_crossing_cm +
      calibration.first_fruitlet_offset_cm;
  for (std::size_t q = 0; q < kFirstFruitletQuantiles.size(); ++q) {
    out.first_fruit_quantiles_cm[q] = fruit_px->quantiles_px[q] * out.cm_per_px;
    out.first_fruitlet_distance_cm +=
        calibration.first_fruitlet_quantile_weights[q] * out.first_fruit_quantiles_cm[q];
  }
}

}  // namespace

PerceptionResult perceive(const PerceptionInput& input, const PerceptionParams& params) {
  PerceptionResult out;
  const CameraIntrinsics& k = input.intrinsics;
  out.segmentation = segment_spikelets(input.bgr, input.grey, params.segmentation);
  if (!input.grey) add_lit_fruit(input.bgr, params.segmentation.colour, out.segmentation);
  const Segmentation& seg = out.segmentation;
  out.spikelet_pixels = seg.spikelet_pixels;
  const double image_pixels = static_cast<double>(input.bgr.rows) * input.bgr.cols;
  const double min_pixels =
      std::max<double>(params.min_spikelet_pixels, params.min_spikelet_fraction * image_pixels);
  if (seg.spikelet_pixels < min_pixels) out.quality_flags |= quality::kFewSpikeletPixels;
  if (seg.spikelet_pixels == 0) return out;

  const std::vector<cv::Point2f> points = row_extremes(seg.spikelets, seg.bounds);
  out.found = true;
  if (cut_by_border(points, input.bgr, params.border_margin_px))
    out.quality_flags |= quality::kCutByBorder;

  const Eigen::Vector2d centroid = mask_centroid(seg.spikelets, seg.bounds);
  const Eigen::Vector2d centroid_ideal = to_ideal(centroid, k);
  // The minimum-area box is only the fallback (no rachis, or no axis): measured when needed.
  std::optional<PixelRectangle> min_area_box;
  const auto min_area = [&]() -> const PixelRectangle& {
    if (!min_area_box) min_area_box = measure_rectangle(points, k, 0.5);
    return *min_area_box;
  };
  const std::optional<std::size_t> context = calibration_index(input.whorl, input.epoch);
  const ContextCalibration calibration =
      context ? params.calibration[*context] : ContextCalibration{};
  const std::optional<RachisReading> rachis = bundling_point_on_rachis(seg, centroid, points);
  if (rachis) {
    out.bundling_point_px = rachis->crossing_px;
    out.bundling_point_from_rachis = true;
  } else {
    out.bundling_point_px = bundling_point_of_box_px(min_area(), k);
  }

  // The range turns pixels into cm at the bundling point (and the combination's calibration,
  // which is in cm, into pixels).
  const bool range_usable = range_is_usable(input.range, out.quality_flags);
  Eigen::Vector2d bp_ideal = to_ideal(out.bundling_point_px, k);
  if (range_usable) {
    locate_bundling_point(input, bp_ideal, out);
    // An implausible range gives no trustworthy cm: the calibration is not applied then.
    if (rachis && context && out.cm_per_px > 0.0 &&
        (out.quality_flags & quality::kRangeImplausible) == 0) {
      bp_ideal = calibrated_bundling_point_ideal(input, *rachis, centroid_ideal, calibration, out);
      locate_bundling_point(input, bp_ideal, out);
    }
  }

  // The spikelets' axis: from the bundling point to the silhouette's centroid (DESIGN 4.3).
  const std::optional<Eigen::Vector2d> axis = spikelet_axis(bp_ideal, centroid_ideal);
  out.spikelet_axis_down = axis ? *axis : min_area().axis_down;
  if (axis_above_horizontal(out.spikelet_axis_down))
    out.quality_flags |= quality::kAxisAboveHorizontal;
  out.rectangle = measure_along_axis(points, k, out.spikelet_axis_down, 0.5);
  out.spikelet_angle_deg = out.rectangle.angle_deg;

  const FirstFruitletParams& fd = params.first_fruitlet;
  const double window_px =
      std::max<double>(fd.min_window_px, fd.window_fraction * out.rectangle.along_axis_px);
  const std::optional<FirstFruitletReading> fruit_px =
      first_fruitlet_crossing_px(seg, bp_ideal, out.spikelet_axis_down, k, window_px);
  if (!fruit_px) out.quality_flags |= quality::kFirstFruitletUnmeasured;
  if (!range_usable) return out;
  measure_in_cm(fruit_px, calibration, out);
  return out;
}

}  // namespace datethin::vision
