#include "generator_config.hpp"

#include <cmath>

#include "datethin/runtime/units.hpp"

namespace datethin::generator {
namespace {

constexpr int kReferenceWidthPx = 1280;  // camera_focal_length_px is given for this width
constexpr int kMaxFrameSidePx = 4096;    // 4096 x 4096 x 3 = MAX_IMAGE_BYTES of the contract

}  // namespace

runtime::ConfigSchema config_schema() {
  return runtime::ConfigSchema()
      .number("camera_x_m", 0.0, "fixed camera position in the base frame, x (toward the bunch)",
              -5.0, 5.0)
      .number("camera_y_m", 0.0, "fixed camera position, y (robot's left)", -5.0, 5.0)
      .number("camera_z_m", 1.2, "fixed camera position, z (up)", 0.0, 10.0)
      .number("camera_yaw_deg", 0.0, "fixed camera: optical axis turned from base +x toward +y",
              -180.0, 180.0)
      .number("camera_pitch_deg", 0.0, "fixed camera: optical axis tilted up from the horizontal",
              -89.0, 89.0)
      .number("camera_roll_deg", 0.0, "camera rotation about its optical axis", -180.0, 180.0)
      .number("camera_focal_length_px", 1000.0,
              "focal length for a 1280 px wide frame (scaled with the width)", 100.0, 20000.0)
      .integer("frame_width_px", 1280, "default frame width (--width overrides)", 16,
               kMaxFrameSidePx)
      .integer("frame_height_px", 960, "default frame height (--height overrides)", 16,
               kMaxFrameSidePx)
      .number("bunch_distance_m", 1.6,
              "bunch centre in front of the fixed camera, along its optical axis", 0.3, 10.0)
      .number("camera_rate_hz", 10.0,
              "frames per second per swaying bunch (--camera-rate overrides)", 0.1, 100.0)
      .number("outcome_timeout_s", 60.0,
              "runtime-clock seconds a bunch waits for its TaskOutcome (--outcome-timeout)", 0.1,
              86400.0)
      .number("reoffer_after_s", 10.0,
              "runtime-clock seconds before a bunch whose frame no sensor-fusion received is "
              "offered again",
              0.1, 86400.0)
      .integer("reoffer_max", 3,
               "offers of a bunch after the first before it ends FAILED at the generator", 0, 100)
      .number("sway_amplitude_deg", 4.0, "pendulum amplitude of a swaying bunch", 0.0, 30.0)
      .number("sway_period_s", 6.0, "pendulum period", 0.5, 120.0)
      .number("sway_axis_azimuth_deg", 0.0,
              "horizontal swing axis, from base +x toward +y (0: swings across the view)", -180.0,
              180.0)
      .number("sway_stalk_length_m", 0.4,
              "pivot height above the top of the viewed rachis (the fruit stalk)", 0.0, 3.0)
      .number("hand_eye_x_m", 0.0, "arm camera: camera position in the tool frame, x", -1.0, 1.0)
      .number("hand_eye_y_m", 0.0, "arm camera: camera position in the tool frame, y", -1.0, 1.0)
      .number("hand_eye_z_m", 0.0, "arm camera: camera position in the tool frame, z", -1.0, 1.0)
      .number("hand_eye_yaw_deg", 0.0, "arm camera: rotation about tool z", -180.0, 180.0)
      .number("hand_eye_pitch_deg", 0.0, "arm camera: then about tool y", -180.0, 180.0)
      .number("hand_eye_roll_deg", 0.0, "arm camera: then about tool x", -180.0, 180.0)
      .number("arm_state_max_age_s", 1.0,
              "arm camera: frames wait while the newest ArmState is older", 0.05, 60.0)
      .string("camera_id", "generator-camera", "CameraFrame key")
      .string("sonar_id", "generator-sonar", "SonarReading key")
      .string("tree_label", "synthetic", "capture context tree label")
      .string("row_label", "", "capture context row label")
      .number("sonar_load_error_fraction", 0.10,
              "half-width of the sonar's uniform fruitlet-load error", 0.0, 0.5)
      .number("sonar_range_error_m", 0.01, "half-width of the sonar's uniform range error", 0.0,
              0.5)
      .string("first_fruitlet", "per-bunch",
              "how p14 is drawn: per-bunch (the bunch model) or per-spikelet (thesis 3.2.3's "
              "per-curve reading, for "
              "the sensitivity run only; --first-fruitlet overrides)");
}

bunch::FirstFruitletReading first_fruitlet_reading(const std::string& name) {
  if (name == "per-bunch") return bunch::FirstFruitletReading::per_bunch;
  if (name == "per-spikelet") return bunch::FirstFruitletReading::per_spikelet;
  throw runtime::ConfigError("first_fruitlet is '" + name + "': per-bunch or per-spikelet");
}

namespace {

// The options of the service itself (publishing bunches over DDS).
void add_service_options(CLI::App& app, ServiceOptions& s) {
  app.add_option("--count", s.count, "bunches to publish")->check(CLI::Range(1, 1000000));
  app.add_option("--rate", s.rate_hz, "bunches per second (runtime clock)")
      ->check(CLI::Range(0.001, 1000.0));
  auto* whorl =
      app.add_option("--whorl", s.whorl, "whorl 1..3 (default 1)")->check(CLI::Range(1, 3));
  auto* epoch =
      app.add_option("--epoch", s.epoch, "epoch 1..3 (default 1)")->check(CLI::Range(1, 3));
  auto* mix = app.add_flag("--mix", s.mix, "mixed whorl x epoch combinations, drawn from the seed");
  mix->excludes(whorl)->excludes(epoch);
  app.add_option("--seed", s.seed, "run seed; bunch i gets the dataset seed bunch_seed(seed, i)");
  app.add_option("--first-id", s.first_id, "bunch id (= task id) of the first bunch")
      ->check(CLI::Range(1.0, 1e18));
  app.add_option("--width", s.width_px, "frame width in pixels")
      ->check(CLI::Range(16, kMaxFrameSidePx));
  app.add_option("--height", s.height_px, "frame height in pixels")
      ->check(CLI::Range(16, kMaxFrameSidePx));
  app.add_flag("--clutter", s.clutter,
               "procedural background (sky, trunks, fronds, other bunches)");
  app.add_flag("--sway", s.sway,
               "bunches swing as slow pendulums; frames repeat at --camera-rate while pending");
  app.add_option("--camera-rate", s.camera_rate_hz, "frames per second per swaying bunch")
      ->check(CLI::Range(0.1, 100.0));
  app.add_option("--outcome-timeout", s.outcome_timeout_s,
                 "seconds each bunch waits for its TaskOutcome")
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("--wait-matched", s.wait_matched,
                 "before the first bunch, wait for this many readers of each of CameraFrame, "
                 "SonarReading and BunchTruth");
  app.add_option("--camera", s.camera,
                 "camera mount: fixed (platform) or arm (ArmState tool pose + hand-eye)")
      ->check(CLI::IsMember({"fixed", "arm"}));
  app.add_option("--arm-id", s.arm_id, "arm camera: follow this arm's ArmState (default: any arm)");
  app.add_option("--resume-since", s.resume_since_wall_ns,
                 "resume a batch after a restart: TaskOutcomes stamped since this wall time (ns) "
                 "end their bunches "
                 "(the launcher's x-restart-args pass the first start)");
  app.add_option("--ended-file", s.ended_file,
                 "where the ended bunches are kept for a resume (default: "
                 "datethin-INSTANCE-domainN.ended in the "
                 "temporary directory; emptied by a fresh batch)");
}

// The offline `dataset` subcommand.
CLI::App* add_dataset_command(CLI::App& app, DatasetOptions& d) {
  CLI::App* cmd = app.add_subcommand(
      "dataset",
      "offline, no DDS: DIR/train.csv and DIR/test.csv (task parameters perceived from the "
      "rendered frames, "
      "FL,LS,WS,AS,L plus ground truth), or with --count only the ground truth DIR/bunches.csv");
  cmd->add_option("--whorl", d.whorl, "whorl 1..3")->required()->check(CLI::Range(1, 3));
  cmd->add_option("--epoch", d.epoch, "epoch 1..3")->required()->check(CLI::Range(1, 3));
  auto* count =
      cmd->add_option("--count", d.count,
                      "ground truth only: DIR/bunches.csv of this many bunches, no perception")
          ->check(CLI::Range(1, 10000000));
  cmd->add_option("--train", d.train, "rows of DIR/train.csv (default 800, thesis 5.2.2)")
      ->check(CLI::Range(0, 10000000))
      ->excludes(count);
  cmd->add_option("--test", d.test,
                  "rows of DIR/test.csv, the bunches after the train rows (default 200)")
      ->check(CLI::Range(0, 10000000))
      ->excludes(count);
  cmd->add_option("--seed", d.seed, "dataset seed")->required();
  cmd->add_option("--out", d.out_dir, "output folder (created)")->required();
  cmd->add_option("--first-id", d.first_id, "id of the first bunch")->check(CLI::Range(1.0, 1e18));
  cmd->add_flag("--images", d.images, "one PNG per bunch (bunch_000001.png ...)");
  cmd->add_flag("--debug-images", d.debug_images,
                "train/test: one perception picture per bunch (debug_000001.png: mask outline, "
                "rectangle, bundling point)")
      ->excludes(count);
  cmd->add_flag("--clutter", d.clutter,
                "cluttered background in the frames (with --count: in the PNGs, needs --images)");
  cmd->add_option("--threads", d.threads, "worker threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  cmd->add_option(
         "--first-fruitlet", d.first_fruitlet,
         "how p14 is drawn: per-bunch (default, the bunch model) or per-spikelet (sensitivity run)")
      ->check(CLI::IsMember({"per-bunch", "per-spikelet"}));
  cmd->add_option("--width", d.width_px, "image width in pixels")
      ->check(CLI::Range(16, kMaxFrameSidePx));
  cmd->add_option("--height", d.height_px, "image height in pixels")
      ->check(CLI::Range(16, kMaxFrameSidePx));
  return cmd;
}

}  // namespace

CLI::App* add_command_line(CLI::App& app, ServiceOptions& s, DatasetOptions& d) {
  add_service_options(app, s);
  return add_dataset_command(app, d);
}

Eigen::Isometry3d camera_pose(const Eigen::Vector3d& position_m, double yaw_deg, double pitch_deg,
                              double roll_deg) {
  // Pitch up turns the optical axis (base +x at rest) toward +z: a negative rotation about base y.
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(yaw_deg * runtime::kRadPerDeg, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(-pitch_deg * runtime::kRadPerDeg, Eigen::Vector3d::UnitY()))
          .toRotationMatrix() *
      bunch::default_camera_pose().linear() *
      Eigen::AngleAxisd(roll_deg * runtime::kRadPerDeg, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = position_m;
  return pose;
}

Eigen::Isometry3d tool_pose(const Eigen::Vector3d& position_m, double yaw_deg, double pitch_deg,
                            double roll_deg) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw_deg * runtime::kRadPerDeg, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(pitch_deg * runtime::kRadPerDeg, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(roll_deg * runtime::kRadPerDeg, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = position_m;
  return pose;
}

bunch::PinholeCamera camera_from_config(const runtime::Config& config, int width_px,
                                        int height_px) {
  bunch::PinholeCamera camera;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.fx_px = camera.fy_px =
      config.number("camera_focal_length_px") * width_px / kReferenceWidthPx;
  camera.cx_px = 0.5 * (width_px - 1);
  camera.cy_px = 0.5 * (height_px - 1);
  camera.base_T_camera = camera_pose(
      {config.number("camera_x_m"), config.number("camera_y_m"), config.number("camera_z_m")},
      config.number("camera_yaw_deg"), config.number("camera_pitch_deg"),
      config.number("camera_roll_deg"));
  return camera;
}

GeneratorSettings resolve_settings(const runtime::Config& config, const ServiceOptions& o) {
  GeneratorSettings s;
  s.count = o.count;
  s.rate_hz = o.rate_hz;
  if (!o.mix) {
    s.whorl = bunch::whorl_from_int(o.whorl);
    s.epoch = bunch::epoch_from_int(o.epoch);
    if (!s.whorl || !s.epoch) throw runtime::ConfigError("--whorl and --epoch take 1, 2 or 3");
  }
  s.seed = o.seed;
  s.first_id = o.first_id;
  // Ids stay unique and non-zero (0 means "unknown bunch" in the contract).
  if (s.first_id == 0 || s.first_id > UINT64_MAX - static_cast<std::uint64_t>(s.count)) {
    throw runtime::ConfigError("--first-id must leave room for --count ids above 0");
  }
  s.clutter = o.clutter;
  s.sway = o.sway;
  s.camera_rate_hz = o.camera_rate_hz.value_or(config.number("camera_rate_hz"));
  s.outcome_timeout_s = o.outcome_timeout_s.value_or(config.number("outcome_timeout_s"));
  s.wait_matched = o.wait_matched;
  s.reoffer_after_s = config.number("reoffer_after_s");
  s.reoffer_max = static_cast<int>(config.integer("reoffer_max"));
  s.resume_since_wall_ns = o.resume_since_wall_ns;
  s.ended_file = o.ended_file;
  s.mount = o.camera == "arm" ? CameraMount::arm : CameraMount::fixed;
  s.arm_id = o.arm_id;
  runtime::check_label("--arm-id", s.arm_id, false);
  s.arm_state_max_age_s = config.number("arm_state_max_age_s");

  const int width = o.width_px.value_or(static_cast<int>(config.integer("frame_width_px")));
  const int height = o.height_px.value_or(static_cast<int>(config.integer("frame_height_px")));
  s.fixed_camera = camera_from_config(config, width, height);
  s.tool_T_camera = tool_pose(
      {config.number("hand_eye_x_m"), config.number("hand_eye_y_m"), config.number("hand_eye_z_m")},
      config.number("hand_eye_yaw_deg"), config.number("hand_eye_pitch_deg"),
      config.number("hand_eye_roll_deg"));
  s.bunch_distance_m = config.number("bunch_distance_m");
  s.rules.first_fruitlet = first_fruitlet_reading(config.string("first_fruitlet"));

  s.sway_amplitude_deg = config.number("sway_amplitude_deg");
  s.sway_period_s = config.number("sway_period_s");
  s.sway_axis_azimuth_deg = config.number("sway_axis_azimuth_deg");
  s.sway_stalk_length_m = config.number("sway_stalk_length_m");

  s.camera_id = config.string("camera_id");
  s.sonar_id = config.string("sonar_id");
  s.tree_label = config.string("tree_label");
  s.row_label = config.string("row_label");
  runtime::check_label("config key 'camera_id'", s.camera_id, true);
  runtime::check_label("config key 'sonar_id'", s.sonar_id, true);
  runtime::check_label("config key 'tree_label'", s.tree_label, false);
  runtime::check_label("config key 'row_label'", s.row_label, false);
  s.sonar_load_error_fraction = config.number("sonar_load_error_fraction");
  s.sonar_range_error_m = config.number("sonar_range_error_m");
  return s;
}

}  // namespace datethin::generator
