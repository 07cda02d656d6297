// Perception against truth: for each whorl x epoch, N bunches rendered clean and cluttered, LS, WS,
// AS from the image against the minimum-area rectangle of the exact projected 3-D silhouette
// (silhouette_outline_points + cv::minAreaRect, converted at the same depth); the bundling point
// against the true one; and the time per frame of perceive().
//   vision_bench [bunches_per_combination=100] [width=640] [height=480] [dump_dir]
// With dump_dir, frames with an LS or WS error over 2 % or an AS error over 1 degree are written there.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/vision/draw.hpp"
#include "datethin/vision/perception.hpp"

#include <opencv2/imgcodecs.hpp>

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

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::max(1, std::atoi(argv[1])) : 100;
  const int width = argc > 2 ? std::atoi(argv[2]) : 640;
  const int height = argc > 3 ? std::atoi(argv[3]) : 480;
  const std::string dump = argc > 4 ? argv[4] : "";
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(width, height);
  const dv::CameraIntrinsics k = intrinsics(camera);
  db::BunchRenderer renderer;
  std::printf("%d bunches per combination, %dx%d; relative errors in %%, AS in degrees, bundling point in px\n", n, width, height);
  std::printf("| whorl | epoch | background | LS median | LS p90 | LS max | WS median | WS p90 | WS max | AS median | AS p90 | AS max | BP median px | BP p90 px | flagged | ms/frame median |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  Stats all_time;
  Stats all_cpu;
  for (const auto& set : db::table2_all()) {
    for (const bool clutter : {false, true}) {
      Stats ls, ws, as, bp, ms;
      int flagged = 0;
      cv::Mat image;
      for (int i = 0; i < n; ++i) {
        const std::uint64_t seed = 7919ULL * static_cast<std::uint64_t>(i) + 101ULL;
        const db::Bunch bunch = db::generate_bunch(set.whorl, set.epoch, seed);
        const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
        renderer.render(bunch, pose, camera, {.clutter = clutter, .clutter_seed = seed}, image);
        const Eigen::Vector3d bp_true = db::bundling_point_base_m(bunch, pose);
        dv::PerceptionInput in;
        in.bgr = image;
        in.intrinsics = k;
        in.base_T_camera = camera.base_T_camera;
        in.range = dv::RangeMeasurement{.range_m = (bp_true - camera.base_T_camera.translation()).norm(),
                                        .sensor_position_base_m = camera.base_T_camera.translation()};
        const double c0 = thread_cpu_ms();
        const auto t0 = std::chrono::steady_clock::now();
        const dv::PerceptionResult r = dv::perceive(in);
        const auto t1 = std::chrono::steady_clock::now();
        all_cpu.add(thread_cpu_ms() - c0);
        ms.add(std::chrono::duration<double, std::milli>(t1 - t0).count());
        all_time.add(std::chrono::duration<double, std::milli>(t1 - t0).count());
        if (r.quality_flags != 0) ++flagged;
        const auto points = db::silhouette_outline_points(db::silhouette(bunch, pose), camera);
        const dv::PixelRectangle ref = dv::measure_rectangle(points, k, 0.0);
        const double ref_ls = dv::pixels_to_cm(ref.long_side_px, r.bundling_depth_m, k);
        const double ref_ws = dv::pixels_to_cm(ref.short_side_px, r.bundling_depth_m, k);
        ls.add(100.0 * std::abs(r.spikelet_length_cm - ref_ls) / ref_ls);
        ws.add(100.0 * std::abs(r.spikelet_width_cm - ref_ws) / ref_ws);
        as.add(std::abs(dv::angle_difference_deg(r.spikelet_angle_deg, ref.angle_deg)));
        const auto bp_px = camera.project(bp_true);
        bp.add(bp_px ? (r.bundling_point_px - *bp_px).norm() : 1e9);
        if (!dump.empty() && (ls.v.back() > 2.0 || ws.v.back() > 2.0 || as.v.back() > 1.0)) {
          const std::string name = dump + "/w" + std::to_string(static_cast<int>(set.whorl)) + "e" +
                                   std::to_string(static_cast<int>(set.epoch)) + (clutter ? "c" : "n") + "-" + std::to_string(i) + ".png";
          cv::imwrite(name, dv::draw_result(image, r, &ref));
        }
      }
      std::printf("| %d | %d | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.1f | %d | %.2f |\n",
                  static_cast<int>(set.whorl), static_cast<int>(set.epoch), clutter ? "cluttered" : "clean", ls.q(0.5),
                  ls.q(0.9), ls.q(1.0), ws.q(0.5), ws.q(0.9), ws.q(1.0), as.q(0.5), as.q(0.9), as.q(1.0), bp.q(0.5),
                  bp.q(0.9), flagged, ms.q(0.5));
      std::fflush(stdout);
    }
  }
  std::printf("\nperceive() per frame at %dx%d: wall median %.2f ms, p90 %.2f ms, max %.2f ms; "
              "CPU median %.2f ms, p90 %.2f ms, max %.2f ms\n", width, height, all_time.q(0.5), all_time.q(0.9),
              all_time.q(1.0), all_cpu.q(0.5), all_cpu.q(0.9), all_cpu.q(1.0));
  return 0;
}
