#pragma once
// Pairs what perception and the mapper say about a task with the camera frame it came from, so
// the annotations land on the right image: the box and bundling point when the task's parameters
// come, the cut point (the mapper's goal, projected through the frame's camera) when its meta
// parameters come. The MCAP export and the live bridge both feed it; pure C++, no DDS.

#include "datethin/foxglove/images.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace datethin::foxglove {

// A pinhole camera at a pose in the base frame (camera axes x right, y down, z forward).
struct CameraView {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
};

// The pinhole image of `point_m` (base frame); nullopt behind the camera. Distortion is left
// out: zero for synthetic frames, a few pixels at most for a calibrated live camera near the
// image centre.
[[nodiscard]] std::optional<PixelPoint> project(const Eigen::Vector3d& point_m,
                                                const CameraView& camera);

struct CameraAnnotations {
  std::string camera_id;
  Annotations annotations;
};

class Annotator {
 public:
  void on_frame(const std::string& camera_id, std::uint64_t frame_sequence, CameraView camera);
  // Nullopt when the task's frame was not seen (or is long gone).
  std::optional<CameraAnnotations> on_task(std::uint64_t task_id, const std::string& camera_id,
                                           std::uint64_t frame_sequence,
                                           std::int64_t capture_time_ns,
                                           const std::array<PixelPoint, 4>& box,
                                           PixelPoint bundling_point);
  // The task's annotations again, now with its cut point; nullopt for an unknown task.
  std::optional<CameraAnnotations> on_cut(std::uint64_t task_id, const Eigen::Vector3d& cut_m);

 private:
  struct Task {
    std::string camera_id;
    CameraView camera;
    Annotations annotations;
  };
  std::map<std::pair<std::string, std::uint64_t>, CameraView> frames_;  // by camera, sequence
  std::map<std::uint64_t, Task> tasks_;
};

}  // namespace datethin::foxglove
