// Time of perceive() per frame on one core, robust to a shared machine: the frames (all nine
// combinations, clean and cluttered) are rendered first, then each is measured `repeats` times and
// its fastest run kept (the run least disturbed by other processes); prints the median and p90 over
// frames of that per-frame minimum, in thread CPU time and wall time, for perceive() and for its
// segmentation step alone. OpenCV's own threads are switched off (cv::setNumThreads(1)), so this
// is the cost on one core; pass threads=0 to let OpenCV use its thread pool.
//   perception_speed [bunches_per_combination=2] [width=1280] [height=960] [repeats=15] [threads=1]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/runtime/quantile.hpp"
#include "datethin/vision/perception.hpp"

#include <opencv2/core/utility.hpp>

namespace db = datethin::bunch;
namespace dv = datethin::vision;

using datethin::runtime::quantile;

namespace {

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

struct Timed {
  double cpu_ms;
  double wall_ms;
};

template <class F>
Timed fastest(int repeats, F&& f) {
  Timed best{1e300, 1e300};
  for (int r = 0; r < repeats; ++r) {
    const double c0 = thread_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    best.cpu_ms = std::min(best.cpu_ms, thread_cpu_ms() - c0);
    best.wall_ms =
        std::min(best.wall_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::max(1, std::atoi(argv[1])) : 2;
  const int width = argc > 2 ? std::atoi(argv[2]) : 1280;
  const int height = argc > 3 ? std::atoi(argv[3]) : 960;
  const int repeats = argc > 4 ? std::max(1, std::atoi(argv[4])) : 15;
  const int threads = argc > 5 ? std::atoi(argv[5]) : 1;
  cv::setNumThreads(threads);
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(width, height);
  std::vector<dv::PerceptionInput> inputs;
  for (int w = 1; w <= 3; ++w) {
    for (int e = 1; e <= 3; ++e) {
      for (int i = 0; i < n; ++i) {
        const auto seed = static_cast<std::uint64_t>(7919 * (i + 1) + 13 * w + e);
        const db::Bunch bunch =
            db::generate_bunch(*db::whorl_from_int(w), *db::epoch_from_int(e), seed);
        const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
        const Eigen::Vector3d bp = db::bundling_point_base_m(bunch, pose);
        for (const bool clutter : {false, true}) {
          dv::PerceptionInput in;
          in.bgr =
              db::render_bunch(bunch, pose, camera, {.clutter = clutter, .clutter_seed = seed});
          in.intrinsics = {camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, {}};
          in.base_T_camera = camera.base_T_camera;
          in.range =
              dv::RangeMeasurement{.range_m = (bp - camera.base_T_camera.translation()).norm(),
                                   .sensor_position_base_m = camera.base_T_camera.translation()};
          inputs.push_back(in);
        }
      }
    }
  }
  std::vector<double> cpu, wall, seg_cpu, seg_wall;
  int found = 0;
  for (const auto& in : inputs) {
    const Timed t = fastest(repeats, [&] { found += dv::perceive(in).found ? 1 : 0; });
    cpu.push_back(t.cpu_ms);
    wall.push_back(t.wall_ms);
    const Timed s = fastest(repeats, [&] { (void)dv::segment_spikelets(in.bgr, false); });
    seg_cpu.push_back(s.cpu_ms);
    seg_wall.push_back(s.wall_ms);
  }
  std::printf(
      "%zu frames %dx%d (nine combinations x %d, clean and cluttered), fastest of %d runs each, "
      "OpenCV threads %d\n",
      inputs.size(), width, height, n, repeats, cv::getNumThreads());
  std::printf(
      "perceive():          CPU median %.2f ms, p90 %.2f ms; wall median %.2f ms, p90 %.2f ms "
      "(%.0f frames/s)\n",
      quantile(cpu, 0.5), quantile(cpu, 0.9), quantile(wall, 0.5), quantile(wall, 0.9),
      1e3 / quantile(wall, 0.5));
  std::printf(
      "segment_spikelets(): CPU median %.2f ms, p90 %.2f ms; wall median %.2f ms, p90 %.2f ms\n",
      quantile(seg_cpu, 0.5), quantile(seg_cpu, 0.9), quantile(seg_wall, 0.5),
      quantile(seg_wall, 0.9));
  std::printf("found %d of %zu\n", found / repeats, inputs.size());
  return 0;
}
