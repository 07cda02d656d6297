#pragma once
// The bunch-generator's settings: the config schema (JSON file, validated by the runtime), the
// command-line options, and the one struct both end up in. Pure C++, no DDS.

#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/parameter_table.hpp"
#include "datethin/runtime/config.hpp"

#include <CLI/CLI.hpp>

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>

namespace datethin::generator {

// Exit code when some outcomes never arrived (0 ok, 1 failure, 2 usage are the project's).
inline constexpr int kExitOutcomesMissing = 3;

[[nodiscard]] runtime::ConfigSchema config_schema();

enum class CameraMount { fixed, arm };

// What the command line says for the service (live mode). Unset optionals take the config's value.
struct ServiceOptions {
  int count = 1;
  double rate_hz = 1.0;  // bunches per second on the runtime clock
  int whorl = 1;
  int epoch = 1;
  bool mix = false;
  std::uint64_t seed = 1;
  std::uint64_t first_id = 1;
  std::optional<int> width_px;
  std::optional<int> height_px;
  bool clutter = false;
  bool sway = false;
  std::optional<double> camera_rate_hz;
  std::optional<double> outcome_timeout_s;
  std::uint32_t wait_matched = 0;
  std::string camera = "fixed";
  std::string arm_id;  // empty: any arm
  std::optional<std::int64_t> resume_since_wall_ns;
  std::string ended_file;  // empty: default_ended_file(domain, instance)
};

// What the command line says for `dataset` (docs/bunch-generator.md).
struct DatasetOptions {
  int whorl = 1;
  int epoch = 1;
  int count = 0;    // > 0: ground truth only, DIR/bunches.csv of this many rows (no perception)
  int train = 800;  // otherwise DIR/train.csv and DIR/test.csv with the perceived task parameters
  int test = 200;   // (thesis 5.2.2); test rows are the bunches after the train rows
  std::uint64_t seed = 1;
  std::uint64_t first_id = 1;
  std::string out_dir;
  bool images = false;
  bool debug_images = false;
  bool clutter = false;
  int threads = 0;
  std::optional<int> width_px;
  std::optional<int> height_px;
  std::optional<std::string> first_fruitlet;  // overrides the config key first_fruitlet
};

// The config value or --first-fruitlet: "per-bunch" or "per-spikelet"; ConfigError otherwise.
[[nodiscard]] bunch::FirstFruitletReading first_fruitlet_reading(const std::string& name);

// Adds the service options to the top-level app and the `dataset` subcommand; returns it.
CLI::App* add_command_line(CLI::App& app, ServiceOptions& service, DatasetOptions& dataset);

// Everything the node needs, resolved from config and command line, in domain units.
struct GeneratorSettings {
  int count = 1;
  double rate_hz = 1.0;
  std::optional<bunch::Whorl> whorl;  // nullopt with --mix
  std::optional<bunch::Epoch> epoch;
  std::uint64_t seed = 1;
  std::uint64_t first_id = 1;
  bool clutter = false;
  bool sway = false;
  double camera_rate_hz = 10.0;
  double outcome_timeout_s = 60.0;
  std::uint32_t wait_matched = 0;
  // Faults (docs/services.md): a bunch whose frame reached no sensor-fusion (a reader joined after
  // it was offered, and no TaskParameters came) is offered again after reoffer_after_s, and again
  // every reoffer_after_s without TaskParameters, at most reoffer_max times; then it ends FAILED.
  double reoffer_after_s = 10.0;
  int reoffer_max = 3;
  // Set after a restart (the launcher's x-restart-args): TaskOutcomes stamped since this wall
  // time are this batch's; their bunches are not published again.
  std::optional<std::int64_t> resume_since_wall_ns;
  // The bunches that ended, on disk (EndedLedger): what a resumed batch skips. Empty: the default.
  std::string ended_file;
  CameraMount mount = CameraMount::fixed;
  std::string arm_id;
  double arm_state_max_age_s = 1.0;

  bunch::GeometryRules rules;         // the bunch model's choices (config key first_fruitlet)
  bunch::PinholeCamera fixed_camera;  // platform camera (also places the bunch)
  Eigen::Isometry3d tool_T_camera{Eigen::Isometry3d::Identity()};  // hand-eye transform
  double bunch_distance_m = 1.6;  // bunch centre along the fixed camera's optical axis

  double sway_amplitude_deg = 4.0;
  double sway_period_s = 6.0;
  double sway_axis_azimuth_deg = 0.0;  // horizontal axis, from base +x toward base +y
  double sway_stalk_length_m = 0.4;    // pivot above the top of the viewed rachis

  std::string camera_id = "generator-camera";
  std::string sonar_id = "generator-sonar";
  std::string tree_label;
  std::string row_label;
  double sonar_load_error_fraction = 0.10;
  double sonar_range_error_m = 0.01;
};

// Throws runtime::ConfigError (exit 2) on a combination the schema cannot check alone.
[[nodiscard]] GeneratorSettings resolve_settings(const runtime::Config& config,
                                                 const ServiceOptions& options);

// The pinhole camera of the config at a frame size: fx = fy = focal * width / 1280 (square pixels,
// the same horizontal field of view at every size), principal point at the image centre.
[[nodiscard]] bunch::PinholeCamera camera_from_config(const runtime::Config& config, int width_px,
                                                      int height_px);

// Pose from a position and yaw/pitch/roll in degrees, as documented in docs/bunch-generator.md.
// Camera: starts from the library's default orientation (optical axis along base +x), then yaw
// about base z (toward +y is positive), pitch up about the horizontal, roll about the optical axis.
[[nodiscard]] Eigen::Isometry3d camera_pose(const Eigen::Vector3d& position_m, double yaw_deg,
                                            double pitch_deg, double roll_deg);
// Hand-eye: tool_T_camera = translation * Rz(yaw) * Ry(pitch) * Rx(roll), all about tool axes.
[[nodiscard]] Eigen::Isometry3d tool_pose(const Eigen::Vector3d& position_m, double yaw_deg,
                                          double pitch_deg, double roll_deg);

}  // namespace datethin::generator
