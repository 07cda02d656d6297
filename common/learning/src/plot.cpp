#include "datethin/learning/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace datethin::learning {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kDark(90, 90, 90);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

/// Tab10-like palette (BGR).
cv::Scalar palette(std::size_t i) {
  static const cv::Scalar colours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},  {189, 103, 148},
                                       {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return colours[i % 10];
}

/// Viridis-like ramp for t in [0, 1] (BGR).
cv::Scalar ramp(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(0.27 + t * (0.99 - 0.27) * t * 1.0, 0.0, 1.0);
  const double g = std::clamp(0.00 + 0.90 * t, 0.0, 1.0);
  const double b = std::clamp(0.33 + 0.25 * std::sin(3.14159 * t) - 0.2 * t, 0.0, 1.0);
  return {255.0 * b, 255.0 * g, 255.0 * r};
}

std::string format_tick(double v, double step) {
  char buffer[32];
  const int decimals = step >= 1.0 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return buffer;
}

/// "Nice" tick step (1, 2 or 5 times a power of ten) for about `count` ticks over [lo, hi].
double nice_step(double lo, double hi, int count) {
  const double raw = (hi - lo) / std::max(1, count);
  if (!(raw > 0.0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.5, const cv::Scalar& colour = kBlack,
          int align = 0 /* -1 left, 0 centre, 1 right */, int thickness = 1) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, thickness, &base);
  const int x = align < 0 ? at.x : align > 0 ? at.x - size.width : at.x - size.width / 2;
  cv::putText(img, s, {x, at.y + size.height / 2}, kFont, scale, colour, thickness, cv::LINE_AA);
}

void vertical_text(cv::Mat& img, const std::string& s, cv::Point centre, double scale = 0.55) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, 1, &base);
  cv::Mat strip(size.height + base + 6, size.width + 6, img.type(), cv::Scalar(255, 255, 255));
  cv::putText(strip, s, {3, size.height + 2}, kFont, scale, kBlack, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect roi(centre.x - rotated.cols / 2, centre.y - rotated.rows / 2, rotated.cols, rotated.rows);
  if ((roi & cv::Rect(0, 0, img.cols, img.rows)) == roi) rotated.copyTo(img(roi));
}

/// A 2-D plot area with a linear y axis and categorical or linear x.
struct Axes {
  cv::Mat& img;
  cv::Rect area;
  double y_lo, y_hi;
  [[nodiscard]] int y(double v) const {
    return area.y + area.height - static_cast<int>(std::lround((v - y_lo) / (y_hi - y_lo) * area.height));
  }
  void draw_y_axis(const std::string& label, int ticks = 6) const {
    const double step = nice_step(y_lo, y_hi, ticks);
    for (double v = std::ceil(y_lo / step) * step; v <= y_hi + step * 1e-6; v += step) {
      cv::line(img, {area.x, y(v)}, {area.x + area.width, y(v)}, kGrey, 1);
      cv::line(img, {area.x - 5, y(v)}, {area.x, y(v)}, kBlack, 1);
      text(img, format_tick(v, step), {area.x - 8, y(v)}, 0.45, kBlack, 1);
    }
    vertical_text(img, label, {area.x - 62, area.y + area.height / 2});
  }
  void frame() const { cv::rectangle(img, area, kBlack, 1); }
};

void save(const cv::Mat& img, const std::filesystem::path& png) {
  if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path());
  if (!cv::imwrite(png.string(), img)) throw std::runtime_error(png.string() + ": cannot write PNG");
}

}  // namespace

void write_variance_plot(const PcaResult& pca, const std::filesystem::path& png, const std::string& title) {
  const auto k = static_cast<int>(pca.explained_variance_ratio.size());
  if (k == 0) throw std::invalid_argument("write_variance_plot: empty PCA");
  cv::Mat img(600, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes ax{img, cv::Rect(110, 70, 740, 430), 0.0, 100.0};
  text(img, title, {450, 30}, 0.7, kBlack, 0, 2);
  ax.draw_y_axis("variance explained [%]", 10);
  const double slot = static_cast<double>(ax.area.width) / k;
  std::vector<cv::Point> line;
  for (int c = 0; c < k; ++c) {
    const int x0 = ax.area.x + static_cast<int>(slot * c + slot * 0.2);
    const int x1 = ax.area.x + static_cast<int>(slot * (c + 1) - slot * 0.2);
    const double share = 100.0 * pca.explained_variance_ratio(c);
    cv::rectangle(img, cv::Point(x0, ax.y(share)), cv::Point(x1, ax.y(0.0)), palette(0), cv::FILLED);
    char label[16];
    std::snprintf(label, sizeof(label), "%.1f", share);
    text(img, label, {(x0 + x1) / 2, ax.y(share) - 10}, 0.42, kDark);
    const int xc = ax.area.x + static_cast<int>(slot * (c + 0.5));
    line.emplace_back(xc, ax.y(100.0 * pca.cumulative_variance_ratio(c)));
    text(img, "PC" + std::to_string(c + 1), {xc, ax.area.y + ax.area.height + 18}, 0.5);
  }
  cv::line(img, {ax.area.x, ax.y(95.0)}, {ax.area.x + ax.area.width, ax.y(95.0)}, palette(3), 1, cv::LINE_AA);
  text(img, "95 %", {ax.area.x + ax.area.width - 4, ax.y(95.0) - 10}, 0.45, palette(3), 1);
  cv::polylines(img, line, false, palette(1), 2, cv::LINE_AA);
  for (const auto& p : line) cv::circle(img, p, 5, palette(1), cv::FILLED, cv::LINE_AA);
  ax.frame();
  text(img, "principal component", {ax.area.x + ax.area.width / 2, ax.area.y + ax.area.height + 45}, 0.55);
  // Legend.
  const cv::Point lg(ax.area.x + 15, ax.area.y + 15);
  cv::rectangle(img, lg, lg + cv::Point(18, 12), palette(0), cv::FILLED);
  text(img, "per component", lg + cv::Point(26, 6), 0.45, kBlack, -1);
  cv::line(img, lg + cv::Point(0, 30), lg + cv::Point(18, 30), palette(1), 2, cv::LINE_AA);
  text(img, "cumulative", lg + cv::Point(26, 30), 0.45, kBlack, -1);
  save(img, png);
}

void write_loadings_plot(const PcaResult& pca, const std::filesystem::path& png, int components, const std::string& title) {
  const auto p = static_cast<int>(pca.loadings.cols());
  const int k = components <= 0 ? static_cast<int>(pca.loadings.rows()) : std::min<int>(components, static_cast<int>(pca.loadings.rows()));
  if (k == 0 || p == 0) throw std::invalid_argument("write_loadings_plot: empty PCA");
  cv::Mat img(600, 960, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes ax{img, cv::Rect(110, 70, 700, 430), -1.0, 1.0};
  text(img, title, {460, 30}, 0.7, kBlack, 0, 2);
  ax.draw_y_axis("weight in component", 8);
  const double slot = static_cast<double>(ax.area.width) / k;
  const double bar = slot * 0.8 / p;
  for (int c = 0; c < k; ++c) {
    for (int j = 0; j < p; ++j) {
      const int x0 = ax.area.x + static_cast<int>(slot * c + slot * 0.1 + bar * j);
      const int x1 = static_cast<int>(x0 + bar) - 1;
      const double w = pca.loadings(c, j);
      cv::rectangle(img, cv::Point(x0, ax.y(std::max(w, 0.0))), cv::Point(x1, ax.y(std::min(w, 0.0))), palette(static_cast<std::size_t>(j)), cv::FILLED);
    }
    char label[48];
    std::snprintf(label, sizeof(label), "PC%d (%.0f%%)", c + 1, 100.0 * pca.explained_variance_ratio(c));
    text(img, label, {ax.area.x + static_cast<int>(slot * (c + 0.5)), ax.area.y + ax.area.height + 18}, 0.45);
  }
  cv::line(img, {ax.area.x, ax.y(0.0)}, {ax.area.x + ax.area.width, ax.y(0.0)}, kBlack, 1);
  ax.frame();
  text(img, "principal component (share of variance)", {ax.area.x + ax.area.width / 2, ax.area.y + ax.area.height + 45}, 0.55);
  for (int j = 0; j < p; ++j) {
    const cv::Point lg(ax.area.x + ax.area.width + 20, ax.area.y + 10 + 26 * j);
    cv::rectangle(img, lg, lg + cv::Point(18, 14), palette(static_cast<std::size_t>(j)), cv::FILLED);
    text(img, pca.parameter_names[static_cast<std::size_t>(j)], lg + cv::Point(26, 7), 0.5, kBlack, -1);
  }
  save(img, png);
}

void write_scatter3d_plot(const Eigen::MatrixXd& points, const std::filesystem::path& png, const std::string& title,
                          const std::array<std::string, 3>& axis_labels) {
  if (points.cols() < 3 || points.rows() == 0) throw std::invalid_argument("write_scatter3d_plot: need n x 3 points");
  const Eigen::RowVector3d lo = points.leftCols(3).colwise().minCoeff();
  const Eigen::RowVector3d hi = points.leftCols(3).colwise().maxCoeff();
  const Eigen::RowVector3d span = (hi - lo).cwiseMax(1e-12);
  // Oblique view like matplotlib's default (azimuth -60 deg, elevation 30 deg) on the unit cube.
  const double az = -60.0 * 3.14159265358979 / 180.0, el = 30.0 * 3.14159265358979 / 180.0;
  const auto project = [&](const Eigen::Vector3d& u) {  // u in [0,1]^3, centred at 0.5
    const Eigen::Vector3d c = u.array() - 0.5;
    const double xr = c.x() * std::cos(az) - c.y() * std::sin(az);
    const double yr = c.x() * std::sin(az) + c.y() * std::cos(az);
    const double sx = xr;
    const double sy = c.z() * std::cos(el) - yr * std::sin(el);
    const double depth = yr * std::cos(el) + c.z() * std::sin(el);
    return Eigen::Vector3d(sx, sy, depth);
  };
  cv::Mat img(800, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  const double scale = 370.0;
  const cv::Point2d centre(420.0, 390.0);
  const auto to_px = [&](const Eigen::Vector3d& s) {
    return cv::Point(static_cast<int>(std::lround(centre.x + scale * s.x())), static_cast<int>(std::lround(centre.y - scale * s.y())));
  };
  text(img, title, {450, 30}, 0.7, kBlack, 0, 2);
  // Back panes: the three faces at x=0 / y=1 / z=0 (seen from this view) with grid lines.
  const double steps[3] = {nice_step(lo(0), hi(0), 5), nice_step(lo(1), hi(1), 5), nice_step(lo(2), hi(2), 5)};
  const auto unit = [&](int axis, double v) { return (v - lo(axis)) / span(axis); };
  for (int axis = 0; axis < 3; ++axis) {
    for (double v = std::ceil(lo(axis) / steps[axis]) * steps[axis]; v <= hi(axis) + 1e-9 * span(axis); v += steps[axis]) {
      const double u = unit(axis, v);
      Eigen::Vector3d a, b, c;
      if (axis == 0) { a = {u, 1, 0}; b = {u, 1, 1}; c = {u, 0, 0}; }
      else if (axis == 1) { a = {0, u, 0}; b = {0, u, 1}; c = {1, u, 0}; }
      else { a = {0, 0, u}; b = {0, 1, u}; c = {1, 1, u}; }
      cv::line(img, to_px(project(a)), to_px(project(b)), kGrey, 1, cv::LINE_AA);
      cv::line(img, to_px(project(axis == 2 ? b : a)), to_px(project(c)), kGrey, 1, cv::LINE_AA);
    }
  }
  // Cube edges.
  for (int e = 0; e < 12; ++e) {
    const int fixed = e / 4, combo = e % 4;
    Eigen::Vector3d a, b;
    const double p = combo & 1, q = (combo >> 1) & 1;
    if (fixed == 0) { a = {0, p, q}; b = {1, p, q}; }
    else if (fixed == 1) { a = {p, 0, q}; b = {p, 1, q}; }
    else { a = {p, q, 0}; b = {p, q, 1}; }
    cv::line(img, to_px(project(a)), to_px(project(b)), kDark, 1, cv::LINE_AA);
  }
  // Points, back to front, coloured by the third coordinate.
  std::vector<Eigen::Vector3d> projected(static_cast<std::size_t>(points.rows()));
  std::vector<std::size_t> order(projected.size());
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d u = ((points.row(i).leftCols(3) - lo).array() / span.array()).transpose();
    projected[static_cast<std::size_t>(i)] = project(u);
  }
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return projected[a].z() < projected[b].z(); });
  for (const std::size_t i : order) {
    const double t = (points(static_cast<Eigen::Index>(i), 2) - lo(2)) / span(2);
    cv::circle(img, to_px(projected[i]), 3, ramp(t), cv::FILLED, cv::LINE_AA);
    cv::circle(img, to_px(projected[i]), 3, kDark, 1, cv::LINE_AA);
  }
  // Ticks on silhouette edges: for x and y the bottom edge drawn lowest on screen, for z the vertical
  // edge drawn leftmost; labels go outward, away from the box centre.
  const auto tick_axis = [&](int axis) {
    Eigen::Vector3d best_origin = Eigen::Vector3d::Zero();
    double best_score = -1e18;
    for (int corner = 0; corner < 4; ++corner) {
      Eigen::Vector3d o;
      const double p = corner & 1, q = (corner >> 1) & 1;
      if (axis == 0) o = {0.5, p, 0.0 + 0 * q};
      else if (axis == 1) o = {p, 0.5, 0.0 + 0 * q};
      else o = {p, q, 0.5};
      if (axis < 2 && q > 0) continue;  // only bottom edges for x and y
      const Eigen::Vector3d s = project(o);
      const double score = axis < 2 ? -s.y() : -s.x();
      if (score > best_score) {
        best_score = score;
        best_origin = o;
      }
    }
    Eigen::Vector3d outward = best_origin - Eigen::Vector3d::Constant(0.5);
    outward(axis) = 0.0;
    outward.normalize();
    for (double v = std::ceil(lo(axis) / steps[axis]) * steps[axis]; v <= hi(axis) + 1e-9 * span(axis); v += steps[axis]) {
      Eigen::Vector3d p = best_origin;
      p(axis) = unit(axis, v);
      const cv::Point a = to_px(project(p)), b = to_px(project(p + 0.03 * outward));
      cv::line(img, a, b, kBlack, 1, cv::LINE_AA);
      text(img, format_tick(v, steps[axis]), to_px(project(p + 0.10 * outward)), 0.42);
    }
    Eigen::Vector3d mid = best_origin;
    text(img, axis_labels[static_cast<std::size_t>(axis)], to_px(project(mid + 0.24 * outward)), 0.6, kBlack, 0, 1);
  };
  tick_axis(0);
  tick_axis(1);
  tick_axis(2);
  // Colour bar for the third coordinate.
  const cv::Rect bar(840, 200, 18, 360);
  for (int r = 0; r < bar.height; ++r)
    cv::line(img, {bar.x, bar.y + r}, {bar.x + bar.width, bar.y + r}, ramp(1.0 - static_cast<double>(r) / bar.height));
  cv::rectangle(img, bar, kBlack, 1);
  for (double v = std::ceil(lo(2) / steps[2]) * steps[2]; v <= hi(2) + 1e-9 * span(2); v += steps[2]) {
    const int y = bar.y + bar.height - static_cast<int>(std::lround(unit(2, v) * bar.height));
    cv::line(img, {bar.x - 4, y}, {bar.x, y}, kBlack, 1);
    text(img, format_tick(v, steps[2]), {bar.x - 6, y}, 0.4, kBlack, 1);
  }
  text(img, axis_labels[2], {bar.x + bar.width / 2, bar.y - 16}, 0.5);
  save(img, png);
}

}  // namespace datethin::learning
