// docs/img/vision-*.png: the detected rectangle (red), the exact silhouette rectangle (green), the
// spikelet mask outline (cyan), rachis (magenta) and bundling point (blue cross; true one white).
//   vision_figures [out_dir=docs/img]
#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/vision/draw.hpp"

namespace db = datethin::bunch;
namespace dv = datethin::vision;

int main(int argc, char** argv) {
  const std::filesystem::path dir = argc > 1 ? argv[1] : "docs/img";
  std::filesystem::create_directories(dir);
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(640, 480);
  const dv::CameraIntrinsics k{camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, {}};
  struct Case {
    db::Whorl whorl;
    db::Epoch epoch;
    std::uint64_t seed;
    const char* name;
  };
  for (const Case& c : {Case{db::Whorl::first, db::Epoch::first, 42, "w1e1"},
                        Case{db::Whorl::second, db::Epoch::third, 42, "w2e3"},
                        Case{db::Whorl::third, db::Epoch::second, 5, "w3e2"}}) {
    const db::Bunch bunch = db::generate_bunch(c.whorl, c.epoch, c.seed);
    const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
    const Eigen::Vector3d bp = db::bundling_point_base_m(bunch, pose);
    // The exact reference (DESIGN 4.3): the projected silhouette's box along the reference axis.
    const db::AxialTruth truth_axis = db::axial_truth(bunch, pose, camera);
    const dv::PixelRectangle ref =
        dv::measure_along_axis(db::silhouette_outline_points(db::silhouette(bunch, pose), camera),
                               k, truth_axis.axis.direction_ideal, 0.0);
    for (const bool clutter : {false, true}) {
      dv::PerceptionInput in;
      in.bgr = db::render_bunch(bunch, pose, camera, {.clutter = clutter, .clutter_seed = 7});
      in.intrinsics = k;
      in.base_T_camera = camera.base_T_camera;
      in.range = dv::RangeMeasurement{.range_m = (bp - camera.base_T_camera.translation()).norm(),
                                      .sensor_position_base_m = camera.base_T_camera.translation()};
      in.whorl = static_cast<int>(c.whorl);
      in.epoch = static_cast<int>(c.epoch);
      const dv::PerceptionResult r = dv::perceive(in);
      cv::Mat out = dv::draw_result(in.bgr, r, &ref);
      if (const auto truth = camera.project(bp)) {
        cv::drawMarker(out, cv::Point(static_cast<int>(truth->x()), static_cast<int>(truth->y())),
                       cv::Scalar(255, 255, 255), cv::MARKER_TILTED_CROSS, 10, 1, cv::LINE_AA);
      }
      const auto path =
          dir / ("vision-" + std::string(c.name) + (clutter ? "-cluttered.png" : "-clean.png"));
      cv::imwrite(path.string(), out);
      std::printf(
          "wrote %s  LS %.1f WS %.1f AS %.1f (reference %.1f %.1f %.1f at the same depth) flags "
          "%u\n",
          path.c_str(), r.spikelet_length_cm, r.spikelet_width_cm, r.spikelet_angle_deg,
          dv::pixels_to_cm(ref.along_axis_px, r.bundling_depth_m, k),
          dv::pixels_to_cm(ref.across_axis_px, r.bundling_depth_m, k), ref.angle_deg,
          r.quality_flags);
    }
  }
  return 0;
}
