#pragma once
// The live feed's settings: config schema (camera intrinsics and pose, sonar placement, ids), the
// command line (source, sonar log, rate, capture context) and what both resolve to. Pure C++.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>

#include "datethin/runtime/config.hpp"
#include "frame_source.hpp"

namespace datethin::live {

[[nodiscard]] runtime::ConfigSchema config_schema();

/// What the command line says.
struct FeedOptions {
  std::string images_dir;
  std::string video_file;
  std::string device;
  std::string sonar_csv;
  double rate_hz{2.0};
  std::uint64_t count{0};  ///< 0: every frame of the source
  int whorl{0};            ///< 0: unknown (sensor-fusion adds QUALITY_CONTEXT_UNKNOWN)
  int epoch{0};
  std::string tree_label;
  std::string row_label;
  std::string encoding{"file"};
  std::uint32_t wait_matched{0};
  double linger_s{1.0};
};

void add_command_line(CLI::App& app, FeedOptions& options);

/// Pinhole intrinsics; fx_px 0 means "the default camera's": focal_length_px x width / 1280 (the
/// generator's synthetic camera), fy 0 means fy = fx, a negative principal point the image centre.
struct IntrinsicsSettings {
  double fx_px{0.0};
  double fy_px{0.0};
  double cx_px{-1.0};
  double cy_px{-1.0};
  double default_focal_length_px{1000.0};
  std::array<double, 5> distortion{};
};

/// The intrinsics of a frame of this size.
struct FrameIntrinsics {
  double fx_px, fy_px, cx_px, cy_px;
  std::array<double, 5> distortion;
};
[[nodiscard]] FrameIntrinsics intrinsics_for(const IntrinsicsSettings& s, int width_px,
                                             int height_px);

/// Camera pose from a position and yaw/pitch/roll in degrees, the bunch-generator's convention
/// (docs/bunch-generator.md): optical axis along base +x at rest, image right = base -y, image down
/// = base -z; then yaw about base z, pitch up about the horizontal, roll about the optical axis.
[[nodiscard]] Eigen::Isometry3d camera_pose(const Eigen::Vector3d& position_m, double yaw_deg,
                                            double pitch_deg, double roll_deg);

struct FeedSettings {
  FeedOptions options;
  WireEncoding encoding{WireEncoding::as_file};
  std::string camera_id;
  std::string sonar_id;
  IntrinsicsSettings intrinsics;
  Eigen::Isometry3d base_T_camera{Eigen::Isometry3d::Identity()};
  Eigen::Vector3d sonar_offset_m{
      Eigen::Vector3d::Zero()};  ///< sonar = camera position + this (base frame)
  double load_error_fraction{0.10};
};

/// Throws runtime::ConfigError (exit 2) on what the schema and CLI11 cannot check alone: not
/// exactly one source, an unknown encoding, labels too long for the contract.
[[nodiscard]] FeedSettings resolve_settings(const runtime::Config& config,
                                            const FeedOptions& options);

}  // namespace datethin::live
