#pragma once
// Topic samples as the plain values common/foxglove turns into Foxglove's types: the one place
// the MCAP export and the live bridge read a CameraFrame, TaskParameters or MetaParameters for
// Foxglove. Header-only.

#include "datethin/dds/fields.hpp"
#include "datethin/dds/geometry.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/foxglove/annotator.hpp"
#include "datethin/foxglove/images.hpp"

#include "datethin.h"

#include <array>
#include <optional>
#include <string>

namespace datethin::dds {

[[nodiscard]] inline const char* image_encoding_name(datethin_ImageEncoding e) {
  switch (enum_raw(e)) {
    case datethin_ENCODING_MONO8:
      return "mono8";
    case datethin_ENCODING_PNG:
      return "png";
    case datethin_ENCODING_JPEG:
      return "jpeg";
    default:
      return "bgr8";
  }
}

// The frame's pixels as they are (no copy: valid while `f` is).
[[nodiscard]] inline foxglove::Image foxglove_image(const datethin_CameraFrame& f) {
  return {.time_ns = f.header.source_time_ns,
          .frame_id = std::string(get_string(f.camera_id)),
          .encoding = image_encoding_name(f.encoding),
          .width_px = f.width_px,
          .height_px = f.height_px,
          .data = view(f.pixels)};
}

inline void annotate_frame(foxglove::Annotator& a, const datethin_CameraFrame& f) {
  const datethin_CameraIntrinsics& k = f.intrinsics;
  a.on_frame(std::string(get_string(f.camera_id)), f.frame_sequence,
             {.position_m = to_eigen(f.camera_pose.position_m),
              .orientation = to_eigen(f.camera_pose.orientation),
              .fx_px = k.fx_px,
              .fy_px = k.fy_px,
              .cx_px = k.cx_px,
              .cy_px = k.cy_px});
}

[[nodiscard]] inline std::optional<foxglove::CameraAnnotations> annotate_task(
    foxglove::Annotator& a, const datethin_TaskParameters& t) {
  std::array<foxglove::PixelPoint, 4> box;
  for (std::size_t i = 0; i < box.size(); ++i)
    box[i] = {t.box_corners_px[i].u_px, t.box_corners_px[i].v_px};
  return a.on_task(t.task_id, std::string(get_string(t.camera_id)), t.frame_sequence,
                   t.capture_time_ns, box, {t.bundling_point_px.u_px, t.bundling_point_px.v_px});
}

// Thinning tasks only: a throw has no cut.
[[nodiscard]] inline std::optional<foxglove::CameraAnnotations> annotate_cut(
    foxglove::Annotator& a, const datethin_MetaParameters& m) {
  if (m.kind != datethin_TASK_THINNING) return std::nullopt;
  return a.on_cut(m.task_id, to_eigen(m.goal_m));
}

}  // namespace datethin::dds
