// Perception against the exact reference (DESIGN 4.3; issue 19's goals): for each whorl x epoch, N
// bunches rendered clean and cluttered; the bundling point against the true one (cm in the frontal
// plane at its depth), AS against the reference axis (true bundling point to the centroid of the
// projected 3-D silhouette), LS and WS against the projected silhouette's box along that axis, FD
// against the axial distance to the bottom cluster's first fruitlets; and the time per frame.
//   vision_bench [--calibrate] [bunches_per_combination=150] [width=640] [height=480] [dump_dir]
// --calibrate fits the bundling point's shift and FD = scale * crossing + offset on bunches of
// their own seed stream (never the ones measured without it) and writes
// common/vision/src/calibration_table.cpp to stdout. With dump_dir, frames with a bundling point
// error over 1 cm, an AS error over 3 degrees or an FD error over 1.2 cm are written there.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/dataset.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/vision/draw.hpp"
#include "datethin/vision/perception.hpp"

namespace db = datethin::bunch;
namespace dv = datethin::vision;

namespace {

struct Stats {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  [[nodiscard]] double q(double f) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(f * static_cast<double>(v.size() - 1) + 0.5)];
  }
};

// CPU time of this thread: the shared machine's load inflates wall time, not this.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

dv::CameraIntrinsics intrinsics(const db::PinholeCamera& c) {
  return {c.fx_px, c.fy_px, c.cx_px, c.cy_px, {}};
}

// The measured seeds and the calibration's are two streams of the dataset seed function.
constexpr std::uint64_t kMeasureSeed = 0x5EED0001ULL;
constexpr std::uint64_t kCalibrationSeed = 0xCA11B000ULL;

void usage(std::FILE* to) {
  std::fprintf(
      to,
      "usage: vision_bench [--calibrate] [bunches_per_combination=150] [width=640] [height=480] "
      "[dump_dir]\n"
      "Perception against the exact reference for all nine whorl x epoch combinations, clean and\n"
      "cluttered (bundling point, AS, LS, WS, FD) and perceive()'s time per frame. --calibrate "
      "fits\n"
      "the bundling point's shift and FD's calibration on a seed stream of its own and writes\n"
      "common/vision/src/calibration_table.cpp to stdout (progress on stderr).\n");
}

struct Sample {
  db::Whorl whorl;
  db::Epoch epoch;
  bool clutter;
  int index;
  const db::Bunch* bunch;
  const Eigen::Isometry3d* pose;
  const cv::Mat* image;
  const dv::PerceptionResult* result;
  const db::AxialTruth* truth;
  double true_depth_m;
};

// Every combination, clean and cluttered, n bunches each from `base_seed`'s stream: render,
// perceive as sensor-fusion does (range to the bundling point, the epoch from the context).
template <typename Visit, typename Done>
void for_each_bunch(int n, const db::PinholeCamera& camera, const dv::PerceptionParams& params,
                    std::uint64_t base_seed, Stats& wall_ms, Stats& cpu_ms, Visit&& visit,
                    Done&& done) {
  const dv::CameraIntrinsics k = intrinsics(camera);
  db::BunchRenderer renderer;
  cv::Mat image;
  for (const auto& set : db::table2_all()) {
    for (const bool clutter : {false, true}) {
      const std::uint64_t stream = base_seed + 10 * static_cast<std::uint64_t>(set.whorl) +
                                   static_cast<std::uint64_t>(set.epoch) + (clutter ? 100 : 0);
      for (int i = 0; i < n; ++i) {
        const std::uint64_t seed = db::bunch_seed(stream, static_cast<std::uint64_t>(i));
        const db::Bunch bunch = db::generate_bunch(set.whorl, set.epoch, seed);
        const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
        renderer.render(bunch, pose, camera, {.clutter = clutter, .clutter_seed = seed}, image);
        const Eigen::Vector3d bp_true = db::bundling_point_base_m(bunch, pose);
        dv::PerceptionInput in;
        in.bgr = image;
        in.intrinsics = k;
        in.base_T_camera = camera.base_T_camera;
        in.range =
            dv::RangeMeasurement{.range_m = (bp_true - camera.base_T_camera.translation()).norm(),
                                 .sensor_position_base_m = camera.base_T_camera.translation()};
        in.whorl = static_cast<int>(set.whorl);
        in.epoch = static_cast<int>(set.epoch);
        const double c0 = thread_cpu_ms();
        const auto t0 = std::chrono::steady_clock::now();
        const dv::PerceptionResult r = dv::perceive(in, params);
        const auto t1 = std::chrono::steady_clock::now();
        cpu_ms.add(thread_cpu_ms() - c0);
        wall_ms.add(std::chrono::duration<double, std::milli>(t1 - t0).count());
        const db::AxialTruth truth = db::axial_truth(bunch, pose, camera);
        visit(Sample{set.whorl, set.epoch, clutter, i, &bunch, &pose, &image, &r, &truth,
                     camera.to_camera(bp_true).z()});
      }
      done(set.whorl, set.epoch, clutter);
    }
  }
}

double median_of(std::vector<double> v) {
  Stats s{std::move(v)};
  return s.q(0.5);
}

// The calibration's two readings are linear in features perception reports: the bundling point's
// shift below the highest spikelet pixel (fixed, the median, or linear in the dome's features) and
// FD (linear in the crossing alone, or in the crossing and the fruit's quantiles). Linear fits are
// ridge regressions on standardised features, refitted once without the rows whose residual exceeds
// 3 robust sigmas (a misread rachis or a stray fruit must not steer the fit).
struct Row {
  std::vector<double> x;
  double y;
};

struct LinearFit {
  double intercept{0.0};
  std::vector<double> weights;  // empty: the intercept alone
  [[nodiscard]] double predict(const std::vector<double>& x) const {
    double y = intercept;
    for (std::size_t i = 0; i < weights.size(); ++i) y += weights[i] * x[i];
    return y;
  }
};

LinearFit fit_median(const std::vector<Row>& rows) {
  std::vector<double> y;
  for (const auto& r : rows) y.push_back(r.y);
  return {median_of(y), {}};
}

LinearFit fit_ridge_once(const std::vector<Row>& rows, double lambda) {
  const auto n = static_cast<Eigen::Index>(rows.size());
  const auto f = static_cast<Eigen::Index>(rows.front().x.size());
  Eigen::MatrixXd x(n, f);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < f; ++j)
      x(i, j) = rows[static_cast<std::size_t>(i)].x[static_cast<std::size_t>(j)];
    y(i) = rows[static_cast<std::size_t>(i)].y;
  }
  const Eigen::RowVectorXd mean = x.colwise().mean();
  Eigen::MatrixXd z = x.rowwise() - mean;
  Eigen::RowVectorXd sd = (z.colwise().squaredNorm() / static_cast<double>(n)).cwiseSqrt();
  for (Eigen::Index j = 0; j < f; ++j) {
    sd(j) = sd(j) > 1e-9 ? sd(j) : 0.0;  // a constant feature is not used
    z.col(j) = sd(j) > 0.0 ? Eigen::VectorXd(z.col(j) / sd(j)) : Eigen::VectorXd::Zero(n);
  }
  const double y_mean = y.mean();
  const Eigen::MatrixXd a = z.transpose() * z + lambda * Eigen::MatrixXd::Identity(f, f);
  const Eigen::VectorXd wz = a.ldlt().solve(z.transpose() * (y.array() - y_mean).matrix());
  LinearFit fit{y_mean, std::vector<double>(static_cast<std::size_t>(f), 0.0)};
  for (Eigen::Index j = 0; j < f; ++j) {
    const double w = sd(j) > 0.0 ? wz(j) / sd(j) : 0.0;
    fit.weights[static_cast<std::size_t>(j)] = w;
    fit.intercept -= w * mean(j);
  }
  return fit;
}

LinearFit fit_ridge(const std::vector<Row>& rows, double lambda) {
  const LinearFit first = fit_ridge_once(rows, lambda);
  std::vector<double> residual;
  for (const auto& r : rows) residual.push_back(std::abs(r.y - first.predict(r.x)));
  const double limit = 3.0 * 1.4826 * median_of(residual);
  std::vector<Row> kept;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (residual[i] <= limit) kept.push_back(rows[i]);
  }
  return kept.size() > 2 * rows.front().x.size() ? fit_ridge_once(kept, lambda) : first;
}

double p90_error(const LinearFit& fit, const std::vector<Row>& rows) {
  Stats s;
  for (const auto& r : rows) s.add(std::abs(r.y - fit.predict(r.x)));
  return s.q(0.9);
}

std::vector<Row> first_features(const std::vector<Row>& rows) {
  std::vector<Row> out;
  for (const auto& r : rows) out.push_back({{r.x.front()}, r.y});
  return out;
}

struct Choice {
  LinearFit fit;
  std::string label;
  double cv_p90;
};

// The plain reading (the median when `plain_is_median`, else least squares on the first feature
// alone) or ridge on all features with one of a few strengths: whichever has the lower p90 error in
// a two-fold cross-validation on the rows, refitted on all of them. The full model needs 4 rows per
// feature.
Choice choose_fit(const std::vector<Row>& rows, bool plain_is_median, const char* full_label) {
  std::array<std::vector<Row>, 2> fold;
  for (std::size_t i = 0; i < rows.size(); ++i) fold[i % 2].push_back(rows[i]);
  const auto cv = [&](auto&& fit) {
    return 0.5 * (p90_error(fit(fold[0]), fold[1]) + p90_error(fit(fold[1]), fold[0]));
  };
  const auto plain = [&](const std::vector<Row>& r) {
    if (plain_is_median) return fit_median(r);
    LinearFit one = fit_ridge_once(first_features(r), 0.0);
    one.weights.resize(r.front().x.size(), 0.0);
    return one;
  };
  Choice best{plain(rows), plain_is_median ? "fixed" : "crossing alone", cv(plain)};
  if (rows.size() < 4 * rows.front().x.size()) return best;
  for (const double lambda : {1.0, 3.0, 10.0, 30.0, 100.0, 300.0}) {
    const double e = cv([&](const std::vector<Row>& r) { return fit_ridge(r, lambda); });
    if (e < best.cv_p90)
      best = {fit_ridge(rows, lambda),
              std::string(full_label) + ", ridge " + std::to_string(static_cast<int>(lambda)), e};
  }
  return best;
}

std::size_t calibration_cell(const Sample& s) {
  return *dv::calibration_index(static_cast<int>(s.whorl), static_cast<int>(s.epoch));
}

// The progress line of one calibration pass, after each combination and background.
auto calibration_progress(const char* what) {
  return [what](db::Whorl w, db::Epoch e, bool clutter) {
    std::fprintf(stderr, "vision_bench: %s of whorl %d epoch %d %s read\n", what,
                 static_cast<int>(w), static_cast<int>(e), clutter ? "cluttered" : "clean");
  };
}

using CellRows = std::array<std::vector<Row>, 9>;

// Per whorl x epoch: the dome features against the shift (cm, along the true rachis) from the
// read bundling point to the true one.
CellRows read_shift_rows(int n, const db::PinholeCamera& camera, const dv::PerceptionParams& params,
                         Stats& wall, Stats& cpu) {
  const dv::CameraIntrinsics k = intrinsics(camera);
  CellRows shift_rows;
  for_each_bunch(
      n, camera, params, kCalibrationSeed, wall, cpu,
      [&](const Sample& s) {
        if (!s.result->bundling_point_from_rachis) return;
        const db::Silhouette sil = db::silhouette(*s.bunch, *s.pose);
        const auto bottom = camera.project(sil.rachis.points_m.front());
        const auto top = camera.project(sil.rachis.points_m.back());
        if (!bottom || !top) return;
        const Eigen::Vector2d down = (*bottom - *top).normalized();
        const double px = (s.truth->axis.bundling_point_px - s.result->bundling_point_px).dot(down);
        const auto& f = s.result->bundling_point_features;
        shift_rows[calibration_cell(s)].push_back(
            {{f.begin(), f.end()}, dv::pixels_to_cm(px, s.true_depth_m, k)});
      },
      calibration_progress("shifts"));
  return shift_rows;
}

// Per whorl x epoch: the crossing and quantiles (cm) against the true FD.
CellRows read_fd_rows(int n, const db::PinholeCamera& camera, const dv::PerceptionParams& params,
                      Stats& wall, Stats& cpu) {
  CellRows fd_rows;
  for_each_bunch(
      n, camera, params, kCalibrationSeed, wall, cpu,
      [&](const Sample& s) {
        if (s.result->quality_flags & dv::quality::kFirstFruitletUnmeasured) return;
        std::vector<double> x{s.result->first_fruitlet_crossing_cm};
        x.insert(x.end(), s.result->first_fruit_quantiles_cm.begin(),
                 s.result->first_fruit_quantiles_cm.end());
        fd_rows[calibration_cell(s)].push_back({x, s.truth->first_fruitlet_distance_cm});
      },
      calibration_progress("first fruitlets"));
  return fd_rows;
}

void print_table_head(int n, const db::PinholeCamera& camera) {
  std::printf(
      "// Written by `vision_bench --calibrate %d %d %d` (bench/vision): fitted on its own seed "
      "stream,\n"
      "// never on the bunches measured, tested or learned on. Regenerate, do not edit.\n"
      "#include \"datethin/vision/perception.hpp\"\n\nnamespace datethin::vision {\n\n"
      "// The generator's layout.\n// clang-format off\n"
      "const std::array<ContextCalibration, 9> kContextCalibration{{\n",
      n, camera.width_px, camera.height_px);
}

void print_weights(const std::vector<double>& w) {
  if (std::all_of(w.begin(), w.end(), [](double v) { return v == 0.0; })) return;
  for (std::size_t i = 0; i < w.size(); ++i)
    std::printf("%s%.6g", i == 0 ? "" : i % 6 == 0 ? ",\n      " : ", ", w[i]);
}

void print_cell(std::size_t c, const Choice& shift, std::size_t shift_samples, const Choice& fd,
                std::size_t fd_samples) {
  std::printf(
      "    // whorl %zu epoch %zu: bundling point %s from %zu bunches (cross-validated p90 %.2f "
      "cm);\n"
      "    // FD %s from %zu (cross-validated p90 %.2f cm)\n    {%.4f, %.4f, %.4f, {",
      c / 3 + 1, c % 3 + 1, shift.label.c_str(), shift_samples, shift.cv_p90, fd.label.c_str(),
      fd_samples, fd.cv_p90, shift.fit.intercept, fd.fit.weights.front(), fd.fit.intercept);
  print_weights(shift.fit.weights);
  std::printf("}, {");
  print_weights({fd.fit.weights.begin() + 1, fd.fit.weights.end()});
  std::printf("}},\n");
}

// Fits the shipped calibration on the calibration stream, per whorl x epoch: first the
// bundling-point shift, then, with those shifts applied, FD (choose_fit for both). Writes
// calibration_table.cpp to stdout, progress to stderr.
int calibrate(int n, const db::PinholeCamera& camera) {
  dv::PerceptionParams params;
  params.calibration = {};
  Stats wall, cpu;
  const CellRows shift_rows = read_shift_rows(n, camera, params, wall, cpu);
  std::array<Choice, 9> shift;
  for (std::size_t c = 0; c < 9; ++c) {
    if (shift_rows[c].empty()) {
      std::fprintf(stderr,
                   "vision_bench: no rachis read on whorl %zu epoch %zu, cannot calibrate\n",
                   c / 3 + 1, c % 3 + 1);
      return 1;
    }
    shift[c] = choose_fit(shift_rows[c], true, "dome");
    params.calibration[c].bundling_point_shift_cm = shift[c].fit.intercept;
    std::copy(shift[c].fit.weights.begin(), shift[c].fit.weights.end(),
              params.calibration[c].bundling_point_weights.begin());
  }
  const CellRows fd_rows = read_fd_rows(n, camera, params, wall, cpu);
  print_table_head(n, camera);
  for (std::size_t c = 0; c < 9; ++c) {
    if (fd_rows[c].size() < 2) {
      std::fprintf(
          stderr,
          "vision_bench: FD measured on %zu bunches of whorl %zu epoch %zu, too few to calibrate\n",
          fd_rows[c].size(), c / 3 + 1, c % 3 + 1);
      return 1;
    }
    const Choice fd = choose_fit(fd_rows[c], false, "crossing and quantiles");
    print_cell(c, shift[c], shift_rows[c].size(), fd, fd_rows[c].size());
  }
  std::printf("}};\n// clang-format on\n\n}  // namespace datethin::vision\n");
  return 0;
}

// The measured errors of one whorl x epoch x background, printed as a table row.
struct CombinationErrors {
  Stats bp, as, ls, ws, fd, fd_abs, ms, box_ls, box_ws, box_as;
  int flagged = 0;

  void print_row(db::Whorl w, db::Epoch e, bool clutter) {
    std::printf(
        "| %d | %d | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %+.2f | %.2f | %.2f | %d | "
        "%.2f | %.2f | %.2f | "
        "%.2f | %.2f |\n",
        static_cast<int>(w), static_cast<int>(e), clutter ? "cluttered" : "clean", bp.q(0.5),
        bp.q(0.9), as.q(0.5), as.q(0.99), ls.q(0.5), ws.q(0.5), fd.q(0.5), fd_abs.q(0.5),
        fd_abs.q(0.9), flagged, ms.q(0.5), box_ls.q(0.5), box_ws.q(0.5), box_as.q(0.5),
        box_as.q(0.9));
    std::fflush(stdout);
  }
};

// A frame with a large error, with the reference box and the true bundling point (green).
void dump_frame(const std::string& dump, const Sample& s, const dv::PixelRectangle& ref) {
  const std::string name = dump + "/w" + std::to_string(static_cast<int>(s.whorl)) + "e" +
                           std::to_string(static_cast<int>(s.epoch)) + (s.clutter ? "c" : "n") +
                           "-" + std::to_string(s.index) + ".png";
  cv::Mat picture = dv::draw_result(*s.image, *s.result, &ref);
  const Eigen::Vector2d t = s.truth->axis.bundling_point_px;  // the true bundling point, green
  cv::drawMarker(
      picture,
      cv::Point(static_cast<int>(std::lround(t.x())), static_cast<int>(std::lround(t.y()))),
      cv::Scalar(0, 200, 0), cv::MARKER_TILTED_CROSS, 10, 2, cv::LINE_AA);
  cv::imwrite(name, picture);
}

void add_errors(const Sample& s, const db::PinholeCamera& camera, double frame_ms,
                const std::string& dump, CombinationErrors& e) {
  const dv::CameraIntrinsics k = intrinsics(camera);
  const dv::PerceptionResult& r = *s.result;
  e.ms.add(frame_ms);
  if (r.quality_flags != 0) ++e.flagged;
  const auto points = db::silhouette_outline_points(db::silhouette(*s.bunch, *s.pose), camera);
  const dv::PixelRectangle ref =
      dv::measure_along_axis(points, k, s.truth->axis.direction_ideal, 0.0);
  // How far the axis rule departs from the thesis's minimum-area box, both on the exact
  // silhouette.
  const dv::PixelRectangle box = dv::measure_rectangle(points, k, 0.0);
  e.box_ls.add(100.0 * std::abs(box.along_axis_px - ref.along_axis_px) / ref.along_axis_px);
  e.box_ws.add(100.0 * std::abs(box.across_axis_px - ref.across_axis_px) / ref.across_axis_px);
  e.box_as.add(std::abs(dv::angle_difference_deg(box.angle_deg, ref.angle_deg)));
  const double ref_ls = dv::pixels_to_cm(ref.along_axis_px, s.true_depth_m, k);
  const double ref_ws = dv::pixels_to_cm(ref.across_axis_px, s.true_depth_m, k);
  e.bp.add(dv::pixels_to_cm((r.bundling_point_px - s.truth->axis.bundling_point_px).norm(),
                            s.true_depth_m, k));
  e.as.add(std::abs(dv::angle_difference_deg(r.spikelet_angle_deg, ref.angle_deg)));
  e.ls.add(100.0 * std::abs(r.spikelet_length_cm - ref_ls) / ref_ls);
  e.ws.add(100.0 * std::abs(r.spikelet_width_cm - ref_ws) / ref_ws);
  const bool fd_measured = (r.quality_flags & dv::quality::kFirstFruitletUnmeasured) == 0;
  const double fd_error =
      fd_measured ? r.first_fruitlet_distance_cm - s.truth->first_fruitlet_distance_cm : 1e9;
  e.fd.add(fd_error);
  e.fd_abs.add(std::abs(fd_error));
  if (!dump.empty() && (e.bp.v.back() > 1.0 || e.as.v.back() > 3.0 || std::abs(fd_error) > 1.2))
    dump_frame(dump, s, ref);
}

void print_measure_head(int n, int width, int height) {
  std::printf(
      "%d bunches per combination, %dx%d; errors: bundling point in cm, AS in degrees, LS and WS "
      "relative "
      "in %%, FD in cm (signed median, absolute p50 and p90)\n",
      n, width, height);
  std::printf(
      "| whorl | epoch | background | BP p50 | BP p90 | AS p50 | AS p99 | LS p50 | WS p50 | FD p50 "
      "| FD abs p50 | "
      "FD abs p90 | flagged | ms/frame p50 | min-area box vs axis: LS p50 | WS p50 | AS p50 | AS "
      "p90 |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

// The measured stream against the reference, one table row per combination and background.
int measure(int n, int width, int height, const db::PinholeCamera& camera,
            const std::string& dump) {
  print_measure_head(n, width, height);
  Stats all_time, all_cpu;
  CombinationErrors errors;
  for_each_bunch(
      n, camera, dv::PerceptionParams{}, kMeasureSeed, all_time, all_cpu,
      [&](const Sample& s) { add_errors(s, camera, all_time.v.back(), dump, errors); },
      [&](db::Whorl w, db::Epoch e, bool clutter) {
        errors.print_row(w, e, clutter);
        errors = CombinationErrors{};
      });
  std::printf(
      "\nperceive() per frame at %dx%d: wall median %.2f ms, p90 %.2f ms, max %.2f ms; "
      "CPU median %.2f ms, p90 %.2f ms, max %.2f ms\n",
      width, height, all_time.q(0.5), all_time.q(0.9), all_time.q(1.0), all_cpu.q(0.5),
      all_cpu.q(0.9), all_cpu.q(1.0));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    usage(stdout);
    return 0;
  }
  const bool calibration_run = !args.empty() && args[0] == "--calibrate";
  if (calibration_run) args.erase(args.begin());
  const int n = !args.empty() ? std::max(1, std::atoi(args[0].c_str())) : 150;
  const int width = args.size() > 1 ? std::atoi(args[1].c_str()) : 640;
  const int height = args.size() > 2 ? std::atoi(args[2].c_str()) : 480;
  const std::string dump = args.size() > 3 ? args[3] : "";
  if (width < 16 || height < 16) {
    usage(stderr);
    return 2;
  }
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(width, height);
  if (calibration_run) return calibrate(n, camera);
  return measure(n, width, height, camera, dump);
}
