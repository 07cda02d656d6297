// Where sensor-fusion's time goes for one camera frame, in-process (no DDS): the frame and sonar
// reading are built as bunch-generator builds them, then FusionLogic::on_sonar + on_frame (what the
// service does per frame: checks, decode, perceive, pairing) is timed against its parts,
// decode_frame and perceive alone. Each frame is measured `repeats` times (a fresh task id each)
// and its fastest run kept; prints median and p90 over frames. Compare with the stack's "fusion:
// CameraFrame -> TaskParameters" (bench/stack/stack_vs_ddsperf.sh): the rest is transport and
// scheduling.
//   fusion_frame_speed [frames=18] [width=1280] [height=960] [repeats=7]
#include "datethin/runtime/quantile.hpp"
#include "fusion_logic.hpp"
#include "samples.hpp"

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/sonar.hpp"
#include "datethin/runtime/memory.hpp"
#include "datethin/vision/frame.hpp"
#include "datethin/vision/perception.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace db = datethin::bunch;
namespace df = datethin::fusion;
namespace dg = datethin::generator;
namespace dv = datethin::vision;

namespace {

using datethin::runtime::quantile;

template <class F>
double fastest_ms(int repeats, F&& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f(r);
    best = std::min(
        best,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 18;
  const int width = argc > 2 ? std::atoi(argv[2]) : 1280;
  const int height = argc > 3 ? std::atoi(argv[3]) : 960;
  const int repeats = argc > 4 ? std::max(1, std::atoi(argv[4])) : 7;

  // As sensor-fusion runs: perception on one thread (its main.cpp), freed buffers reused
  // (service_main).
  cv::setNumThreads(1);
  (void)datethin::runtime::reuse_freed_memory_for_large_buffers();
  df::FusionLogic logic({});
  const dg::CaptureLabels labels{"cam-bench", "sonar-bench", "", ""};
  std::vector<double> whole_ms, decode_ms, perceive_ms;
  std::uint64_t task_id = 1;
  std::int64_t now_ns = 1'000'000'000;
  int published = 0;
  for (int i = 0; i < frames; ++i) {
    const auto whorl = static_cast<db::Whorl>(1 + i % 3);
    const auto epoch = static_cast<db::Epoch>(1 + (i / 3) % 3);
    const db::Bunch bunch = db::generate_bunch(whorl, epoch, 100 + static_cast<std::uint64_t>(i));
    const db::PinholeCamera camera = db::PinholeCamera{}.resized(width, height);
    const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
    const cv::Mat image = db::render_bunch(bunch, pose, camera);
    db::Engine engine(7 + static_cast<std::uint64_t>(i));
    db::SonarConfig sonar_config;
    sonar_config.base_T_sonar = camera.base_T_camera;
    const db::SonarReading measured = db::read_sonar(bunch, pose, sonar_config, engine);

    whole_ms.push_back(fastest_ms(repeats, [&](int) {
      const std::uint64_t id = task_id++;
      now_ns += 1'000'000;
      datethin_SonarReading reading{};
      dg::fill_sonar_reading(reading, measured, camera.base_T_camera, 0.1, id, 1, labels);
      reading.header.source_time_ns = now_ns;
      datethin_CameraFrame frame{};
      dg::fill_camera_frame(frame, image, camera, id, 1, bunch, labels);
      frame.header.source_time_ns = now_ns;
      (void)logic.on_sonar(reading, now_ns);
      published += static_cast<int>(logic.on_frame(frame, now_ns).parameters.size());
      datethin_TaskOutcome done{};
      done.task_id = id;
      (void)logic.on_outcome(done, now_ns);
    }));
    const dv::FrameView view{
        {image.data, image.total() * image.elemSize()}, image.cols, image.rows, dv::Encoding::bgr8};
    decode_ms.push_back(fastest_ms(repeats, [&](int) { (void)dv::decode_frame(view); }));
    dv::PerceptionInput in;
    in.bgr = image;
    in.intrinsics = {camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, {0, 0, 0, 0, 0}};
    in.base_T_camera = camera.base_T_camera;
    in.range = dv::RangeMeasurement{measured.range_m, camera.base_T_camera.translation()};
    perceive_ms.push_back(fastest_ms(repeats, [&](int) { (void)dv::perceive(in, {}); }));
  }
  std::printf("%d frames %dx%d, fastest of %d runs each; %d of %d gave TaskParameters\n", frames,
              width, height, repeats, published, frames * repeats);
  const auto line = [](const char* what, const std::vector<double>& v) {
    if (v.empty()) return;
    std::printf("  %-44s median %7.3f ms  p90 %7.3f ms\n", what, quantile(v, 0.5),
                quantile(v, 0.9));
  };
  line("on_sonar + on_frame (the service's per frame)", whole_ms);
  line("decode_frame (bgr8 copy)", decode_ms);
  line("perceive", perceive_ms);
  return 0;
}
