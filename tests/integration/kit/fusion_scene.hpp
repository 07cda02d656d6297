#pragma once
// A rendered bunch as sensor-fusion sees it: the frame, the sonar reading and the exact reference
// rectangle, for topic tests that feed the service.
#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/vision/perception.hpp"

#include <cstdint>
#include <vector>

namespace datethin::testkit {

struct Scene {
  datethin::bunch::PinholeCamera camera{datethin::bunch::PinholeCamera{}.resized(640, 480)};
  datethin::bunch::Bunch bunch;
  Eigen::Isometry3d pose;
  cv::Mat image;
  Eigen::Vector3d bundling_point_m;
  double range_m{};
  datethin::vision::PixelRectangle reference;
  double reference_depth_m{};

  explicit Scene(std::uint64_t seed)
      : bunch(datethin::bunch::generate_bunch(datethin::bunch::Whorl::first,
                                              datethin::bunch::Epoch::first, seed)) {
    pose = datethin::bunch::default_bunch_pose(bunch, camera);
    image =
        datethin::bunch::render_bunch(bunch, pose, camera, {.clutter = true, .clutter_seed = seed});
    bundling_point_m = datethin::bunch::bundling_point_base_m(bunch, pose);
    range_m = (bundling_point_m - camera.base_T_camera.translation()).norm();
    // The exact reference of DESIGN 4.3: the projected silhouette's box along the reference axis.
    const datethin::bunch::AxialTruth truth = datethin::bunch::axial_truth(bunch, pose, camera);
    reference =
        datethin::vision::measure_along_axis(datethin::bunch::silhouette_outline_points(
                                                 datethin::bunch::silhouette(bunch, pose), camera),
                                             intrinsics(), truth.axis.direction_ideal, 0.0);
    reference_depth_m = camera.to_camera(bundling_point_m).z();
  }
  [[nodiscard]] datethin::vision::CameraIntrinsics intrinsics() const {
    return {camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, {}};
  }
};

inline datethin_Pose to_pose(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return {{t.translation().x(), t.translation().y(), t.translation().z()},
          {q.w(), q.x(), q.y(), q.z()}};
}

// A CameraFrame viewing `bytes` (kept alive by the caller).
inline void fill_frame(datethin_CameraFrame& f, const Scene& s, std::uint64_t bunch_id,
                       std::uint64_t sequence, std::vector<std::uint8_t>& bytes) {
  f.header.source_time_ns = runtime::wall_now_ns();
  dds::set_string(f.camera_id, "cam-test");
  f.frame_sequence = sequence;
  f.bunch_id = bunch_id;
  f.context.whorl = datethin_WHORL_1;
  f.context.epoch = datethin_EPOCH_1;
  f.width_px = static_cast<std::uint32_t>(s.image.cols);
  f.height_px = static_cast<std::uint32_t>(s.image.rows);
  f.encoding = datethin_ENCODING_BGR8;
  f.intrinsics = {s.camera.fx_px, s.camera.fy_px, s.camera.cx_px, s.camera.cy_px, {0, 0, 0, 0, 0}};
  f.camera_pose = to_pose(s.camera.base_T_camera);
  dds::borrow(f.pixels, bytes.data(), bytes.size());
}

inline void fill_sonar(datethin_SonarReading& r, const Scene& s, std::uint64_t bunch_id,
                       std::int64_t time_ns) {
  r.header.source_time_ns = time_ns;
  dds::set_string(r.sensor_id, "sonar-test");
  r.bunch_id = bunch_id;
  r.range_m = s.range_m;
  r.fruitlet_load_estimate = 4321.0;
  r.fruitlet_load_error_fraction = 0.1;
  r.sensor_pose = to_pose(s.camera.base_T_camera);
}

inline std::vector<std::uint8_t> bytes_of(const cv::Mat& m) {
  return {m.data, m.data + m.total() * m.elemSize()};
}

}  // namespace datethin::testkit
