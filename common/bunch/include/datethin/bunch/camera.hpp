#pragma once
// Synthetic pinhole camera: renders a bunch into a bgr8 image and projects its 3-D silhouette.
//
// Camera optical frame (OpenCV convention): x right, y down, z along the optical axis. The pose
// `base_T_camera` maps camera coordinates (m) to the robot base frame (z up, x toward the bunch).
// The default camera sits on the platform 1.2 m above the base origin looking along +x.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/ground_truth.hpp"

namespace datethin::bunch {

/// Platform-fixed default: 1.2 m up, looking horizontally along base +x.
[[nodiscard]] Eigen::Isometry3d default_camera_pose();
/// Arm-mounted camera: pose from the arm's tool pose (ArmState at capture time) and the hand-eye
/// transform tool_T_camera.
[[nodiscard]] Eigen::Isometry3d arm_mounted_camera_pose(const Eigen::Isometry3d& base_T_tool,
                                                        const Eigen::Isometry3d& tool_T_camera);

struct PinholeCamera {
  int width_px{1280};
  int height_px{960};
  double fx_px{1000.0};
  double fy_px{1000.0};
  double cx_px{639.5};
  double cy_px{479.5};
  Eigen::Isometry3d base_T_camera{default_camera_pose()};

  /// Same field of view at another resolution (intrinsics scaled).
  [[nodiscard]] PinholeCamera resized(int width, int height) const;
  /// Base-frame point (m) -> camera frame (m).
  [[nodiscard]] Eigen::Vector3d to_camera(const Eigen::Vector3d& point_base_m) const;
  /// Pixel of a base-frame point; nullopt behind the camera.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point_base_m) const;
};

/// Default placement of a bunch for a camera: bunch frame axes parallel to the base frame, the
/// bunch's bounding box centred on the optical axis `distance_m` in front of the camera.
[[nodiscard]] Eigen::Isometry3d default_bunch_pose(const Bunch& bunch, const PinholeCamera& camera,
                                                   double distance_m = 1.6);

struct RenderOptions {
  bool clutter{false};  ///< procedural sky, fronds, trunk and other bunches behind the bunch
  std::uint64_t clutter_seed{0};  ///< seeds the background; the bunch itself is unaffected
  GeometryRules rules{};          ///< strand radius used for drawing
};

/// Software renderer with a z-buffer and Lambert/Phong shading. Keeps its buffers between frames
/// (allocation-free after the first frame of a size). Not thread-safe: one per thread.
class BunchRenderer {
 public:
  /// Renders into `image` (resized to the camera, CV_8UC3, bgr8).
  void render(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
              const PinholeCamera& camera, const RenderOptions& options, cv::Mat& image);
  [[nodiscard]] cv::Mat render(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                               const PinholeCamera& camera, const RenderOptions& options = {});

 private:
  struct Splat {
    float x, y, z, radius, r, g, b;
  };
  std::vector<float> depth_;
  std::vector<Splat> splats_;
};

/// One-shot convenience.
[[nodiscard]] cv::Mat render_bunch(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                                   const PinholeCamera& camera, const RenderOptions& options = {});

/// Exact outline points of the projected silhouette: for every sphere (fruitlets, and spheres swept
/// along every tube) the projection of its circle of tangency seen from the camera centre. The
/// convex hull of these points is the hull of the projected silhouette, so cv::minAreaRect on them
/// gives the reference rectangle. `samples` points per sphere. Spheres behind the camera are
/// skipped.
[[nodiscard]] std::vector<cv::Point2f> silhouette_outline_points(const Silhouette& silhouette,
                                                                 const PinholeCamera& camera,
                                                                 int samples = 16,
                                                                 bool include_rachis = false);
/// Binary mask (CV_8UC1, 255 inside) of the projected spikelet tubes and fruitlet spheres.
[[nodiscard]] cv::Mat silhouette_mask(const Silhouette& silhouette, const PinholeCamera& camera,
                                      bool include_rachis = false);

/// The spikelets' axis of the exact reference (DESIGN 4.3): in the image, from the projected
/// bundling point to the centroid of the projected spikelet silhouette (silhouette_mask without the
/// rachis); in 3-D, that direction turned into the camera's frontal plane.
struct ReferenceAxis {
  Eigen::Vector2d bundling_point_px{Eigen::Vector2d::Zero()};
  Eigen::Vector2d silhouette_centroid_px{Eigen::Vector2d::Zero()};
  Eigen::Vector2d direction_ideal{0.0,
                                  1.0};  ///< unit, in square (ideal) pixels: y scaled by fx / fy
  Eigen::Vector3d direction_base{-Eigen::Vector3d::UnitZ()};  ///< unit, base frame
};
/// `silhouette` is silhouette(bunch, base_T_bunch); the bundling point is the bunch frame's origin.
[[nodiscard]] ReferenceAxis reference_spikelet_axis(const Silhouette& silhouette,
                                                    const Eigen::Isometry3d& base_T_bunch,
                                                    const PinholeCamera& camera);

/// The ground truth that depends on the view (DESIGN 4.0 and 4.3): the reference axis and the
/// axial L, FD and target fruits left along it.
struct AxialTruth {
  ReferenceAxis axis;
  double remaining_length_cm{};
  double first_fruitlet_distance_cm{};
  int target_fruits_left{};
};
[[nodiscard]] AxialTruth axial_truth(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                                     const PinholeCamera& camera);

}  // namespace datethin::bunch
