#include "feed_settings.hpp"

#include <cmath>

#include "datethin/runtime/units.hpp"

namespace datethin::live {
namespace {

constexpr int kReferenceWidthPx = 1280;  // default_focal_length_px is given for this width

}  // namespace

runtime::ConfigSchema config_schema() {
  return runtime::ConfigSchema()
      .string("camera_id", "live-camera",
              "CameraFrame key (sensor-fusion hashes it into the live task ids)")
      .string("sonar_id", "live-sonar", "SonarReading key")
      .number("fx_px", 0.0,
              "focal length x in pixels; 0: default_focal_length_px scaled to the frame width", 0.0,
              100000.0)
      .number("fy_px", 0.0, "focal length y in pixels; 0: equal to fx", 0.0, 100000.0)
      .number("cx_px", -1.0, "principal point x; negative: the image centre (width - 1) / 2", -1.0,
              100000.0)
      .number("cy_px", -1.0, "principal point y; negative: the image centre (height - 1) / 2", -1.0,
              100000.0)
      .number("default_focal_length_px", 1000.0,
              "with fx_px 0: focal length for a 1280 px wide frame "
              "(the synthetic camera's)",
              10.0, 100000.0)
      .number("k1", 0.0, "plumb-bob radial distortion k1", -10.0, 10.0)
      .number("k2", 0.0, "plumb-bob radial distortion k2", -10.0, 10.0)
      .number("p1", 0.0, "plumb-bob tangential distortion p1", -10.0, 10.0)
      .number("p2", 0.0, "plumb-bob tangential distortion p2", -10.0, 10.0)
      .number("k3", 0.0, "plumb-bob radial distortion k3", -10.0, 10.0)
      .number("camera_x_m", 0.0, "camera position in the base frame, x (toward the tree)", -5.0,
              5.0)
      .number("camera_y_m", 0.0, "camera position, y (robot's left)", -5.0, 5.0)
      .number("camera_z_m", 1.2, "camera position, z (up)", -1.0, 10.0)
      .number("camera_yaw_deg", 0.0, "optical axis turned from base +x toward +y", -180.0, 180.0)
      .number("camera_pitch_deg", 0.0, "optical axis tilted up from the horizontal", -89.0, 89.0)
      .number("camera_roll_deg", 0.0, "camera rotation about its optical axis", -180.0, 180.0)
      .number("sonar_offset_x_m", 0.0,
              "sonar position = camera position + this offset (base frame), x", -2.0, 2.0)
      .number("sonar_offset_y_m", 0.0, "sonar offset, y", -2.0, 2.0)
      .number("sonar_offset_z_m", 0.0, "sonar offset, z", -2.0, 2.0)
      .number("sonar_load_error_fraction", 0.10,
              "half-width of the sonar's fruitlet-load error, for readings whose CSV row does not "
              "give it",
              0.0, 1.0);
}

void add_command_line(CLI::App& app, FeedOptions& o) {
  auto* source = app.add_option_group("source", "where the frames come from (exactly one)");
  source->add_option("--images", o.images_dir,
                     "directory of image files, published in file-name order");
  source->add_option("--video", o.video_file, "video file (OpenCV VideoCapture)");
  source->add_option("--device", o.device, "camera device: an index (0) or a path (/dev/video0)");
  source->require_option(1);
  app.add_option(
      "--sonar", o.sonar_csv,
      "CSV of sonar readings: range_m, fruitlet_load [, frame] [, fruitlet_load_error_fraction]; "
      "each is published just before its frame");
  app.add_option("--rate", o.rate_hz, "frames per second")->check(CLI::Range(0.01, 1000.0));
  app.add_option("--count", o.count, "stop after this many frames (0: the whole source)");
  app.add_option("--whorl", o.whorl, "capture context: whorl 1..3 (0: unknown)")
      ->check(CLI::Range(0, 3));
  app.add_option("--epoch", o.epoch, "capture context: epoch 1..3 (0: unknown)")
      ->check(CLI::Range(0, 3));
  app.add_option("--tree-label", o.tree_label, "capture context: tree label");
  app.add_option("--row-label", o.row_label, "capture context: row label");
  app.add_option(
         "--encoding", o.encoding,
         "wire encoding: file (PNG/JPEG files as they are, the rest bgr8), bgr8, mono8, png, jpeg")
      ->check(CLI::IsMember({"file", "bgr8", "mono8", "png", "jpeg"}));
  app.add_option("--wait-matched", o.wait_matched,
                 "before the first frame, wait for this many readers of CameraFrame (and of "
                 "SonarReading with --sonar)");
  app.add_option("--linger", o.linger_s,
                 "seconds to stay after the last frame so readers receive it")
      ->check(CLI::Range(0.0, 60.0));
}

FrameIntrinsics intrinsics_for(const IntrinsicsSettings& s, int width_px, int height_px) {
  FrameIntrinsics k{};
  k.fx_px = s.fx_px > 0.0 ? s.fx_px : s.default_focal_length_px * width_px / kReferenceWidthPx;
  k.fy_px = s.fy_px > 0.0 ? s.fy_px : k.fx_px;
  k.cx_px = s.cx_px >= 0.0 ? s.cx_px : 0.5 * (width_px - 1);
  k.cy_px = s.cy_px >= 0.0 ? s.cy_px : 0.5 * (height_px - 1);
  k.distortion = s.distortion;
  return k;
}

Eigen::Isometry3d camera_pose(const Eigen::Vector3d& position_m, double yaw_deg, double pitch_deg,
                              double roll_deg) {
  Eigen::Matrix3d rest;  // columns: the camera's x, y, z axes in the base frame
  rest.col(0) = -Eigen::Vector3d::UnitY();
  rest.col(1) = -Eigen::Vector3d::UnitZ();
  rest.col(2) = Eigen::Vector3d::UnitX();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw_deg * runtime::kRadPerDeg, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(-pitch_deg * runtime::kRadPerDeg, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix() *
                  rest *
                  Eigen::AngleAxisd(roll_deg * runtime::kRadPerDeg, Eigen::Vector3d::UnitZ())
                      .toRotationMatrix();
  pose.translation() = position_m;
  return pose;
}

FeedSettings resolve_settings(const runtime::Config& config, const FeedOptions& options) {
  FeedSettings s;
  s.options = options;
  const int sources = static_cast<int>(!options.images_dir.empty()) +
                      static_cast<int>(!options.video_file.empty()) +
                      static_cast<int>(!options.device.empty());
  if (sources != 1) throw runtime::ConfigError("give exactly one of --images, --video, --device");
  const auto encoding = wire_encoding_from_string(options.encoding);
  if (!encoding)
    throw runtime::ConfigError("--encoding " + options.encoding +
                               " is not one of file, bgr8, mono8, png, jpeg");
  s.encoding = *encoding;
  s.camera_id = config.string("camera_id");
  s.sonar_id = config.string("sonar_id");
  runtime::check_label("config key 'camera_id'", s.camera_id, true);
  runtime::check_label("config key 'sonar_id'", s.sonar_id, true);
  runtime::check_label("--tree-label", options.tree_label, false);
  runtime::check_label("--row-label", options.row_label, false);
  s.intrinsics.fx_px = config.number("fx_px");
  s.intrinsics.fy_px = config.number("fy_px");
  s.intrinsics.cx_px = config.number("cx_px");
  s.intrinsics.cy_px = config.number("cy_px");
  s.intrinsics.default_focal_length_px = config.number("default_focal_length_px");
  s.intrinsics.distortion = {config.number("k1"), config.number("k2"), config.number("p1"),
                             config.number("p2"), config.number("k3")};
  s.base_T_camera = camera_pose(
      {config.number("camera_x_m"), config.number("camera_y_m"), config.number("camera_z_m")},
      config.number("camera_yaw_deg"), config.number("camera_pitch_deg"),
      config.number("camera_roll_deg"));
  s.sonar_offset_m = {config.number("sonar_offset_x_m"), config.number("sonar_offset_y_m"),
                      config.number("sonar_offset_z_m")};
  s.load_error_fraction = config.number("sonar_load_error_fraction");
  return s;
}

}  // namespace datethin::live
