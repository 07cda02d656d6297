#pragma once
// Task parameters of the thinning task from one image (DESIGN 4.3): segment the spikelets, take the
// minimum-area rotated rectangle around them, convert it to cm at the bundling point, find the
// bundling point in the image and in 3-D. Pure functions and value types; nothing here knows DDS.
//
// Conventions (docs/vision.md):
//  - Image coordinates: x right, y down, pixel centres at integers (OpenCV).
//  - Rectangles are measured in the *ideal* image: undistorted, and with y scaled by fx / fy so
//    pixels are square with focal length fx. For synthetic frames this is the image itself.
//  - LS, WS [cm] = side [ideal px] x depth of the bundling point [m] / fx [px] x 100. The depth is
//    the bundling point's z in the camera frame, found from the sonar range along the pixel ray, so
//    this is the exact pinhole scale of the frontal plane through the bundling point.
//  - AS [deg] in (-90, 90]: the long side's angle from the image vertical, positive when its upper
//    end leans to the image right. The long side pointing down, in the camera frame, is
//    (-sin AS, cos AS, 0): that is the direction along which the mapper lays off L.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "datethin/vision/frame.hpp"
#include "datethin/vision/quality.hpp"

namespace datethin::vision {

/// Colour model of a date bunch (HSV, hue in degrees 0..360, saturation 0..1, value 0..255).
/// Defaults are the renderer's materials (common/bunch render.cpp) with margins: straw-orange
/// strands (hue 38.3, saturation 0.72), green to yellow-green fruitlets (hue 84 / 71 / 59 by
/// epoch, saturation 0.63-0.68), a redder brown rachis (hue 33.9, saturation 0.70). The clutter's
/// distant bunches (strands 35.6 / 0.66, fruit 69.5 / 0.58), fronds (84-103 / 0.45-0.58) and
/// trunks (30 / 0.52) fall outside the bands by saturation. Shading scales a material's
/// channels, which keeps its hue and saturation, so these bands hold under any lighting the
/// renderer makes. Real photographs will need their own calibration: unverified.
struct ColourModel {
  double strand_hue_min_deg{36.6};
  double strand_hue_max_deg{40.5};
  double strand_saturation_min{0.68};
  double fruit_hue_min_deg{50.0};
  double fruit_hue_max_deg{95.0};
  double fruit_saturation_min{0.605};
  double rachis_hue_min_deg{31.5};
  double rachis_hue_max_deg{
      36.0};  ///< below the strand band: the rachis is redder than the strands
  double rachis_saturation_min{0.675};
  double value_min{18.0};  ///< darker pixels carry no usable hue
  /// The lit centre of a fruitlet keeps the fruit's hue with less saturation (0.43-0.6 on the
  /// renderer's spheres, a quarter of the silhouette on 3rd-epoch bunches, all on the lit side):
  /// such pixels count as fruit in a row's gap of the bunch's mask that touches its fruit and is at
  /// most `lit_fruit_gap_fraction` of the frame's short side long (10 px at 640x480).
  double fruit_lit_saturation_min{0.35};
  double lit_fruit_gap_fraction{0.02};
};

struct SegmentationParams {
  ColourModel colour;
  /// Grey frames (mono8): the bunch is darker than the sky; Otsu's threshold on the grey level,
  /// no rachis separation (documented limit).
  bool mono_dark_object{true};
  /// Spikelet-coloured components this close to the bunch (fraction of the image diagonal) are
  /// part of it: fruit groups whose strand is hidden behind other fruit.
  double merge_gap_fraction{0.025};
};

/// Result of segmentation, all masks CV_8UC1 (255 inside), the size of the image but `fruitlets`.
struct Segmentation {
  cv::Mat spikelets;  ///< strands and fruitlets of the selected bunch
  cv::Mat rachis;     ///< rachis pixels of the selected bunch (empty mask for grey frames)
  cv::Mat fruitlets;  ///< the fruitlet-coloured part of `spikelets`, over `bounds` only (empty for
                      ///< grey frames)
  int spikelet_pixels{};
  int rachis_pixels{};
  int fruitlet_pixels{};
  cv::Rect bounds;  ///< bounding box of the selected bunch (spikelets and rachis)
};

/// Classifies every pixel by colour (strand, fruitlet, rachis, other), keeps the connected bunch
/// (8-connected strands + fruitlets + rachis) holding the most spikelet pixels, and returns its
/// spikelet and rachis pixels. Clutter behind the bunch that is not bunch-coloured or not connected
/// to it is dropped.
[[nodiscard]] Segmentation segment_spikelets(const cv::Mat& bgr, bool grey,
                                             const SegmentationParams& params = {});

/// The vector kernel of the colour test: "avx2" when the CPU has it, else "sse2" ("scalar" off
/// x86). Chosen once per process; DATETHIN_CPU_DISABLE=AVX2 in the environment forces "sse2".
/// Every kernel gives every pixel the same material.
[[nodiscard]] const char* colour_kernel_name();

/// A box around the spikelets in ideal pixels with the task's reading of it: its sides run along
/// and across an axis pointing down the bunch.
struct PixelRectangle {
  cv::RotatedRect rect;                 ///< in ideal pixels (see the header comment)
  double along_axis_px{};               ///< LS in pixels: the extent along the axis
  double across_axis_px{};              ///< WS in pixels: the extent across it
  double angle_deg{};                   ///< AS convention, (-90, 90]
  Eigen::Vector2d axis_down{0.0, 1.0};  ///< unit vector of the axis, pointing down the bunch
  std::array<cv::Point2f, 4>
      corners_image{};  ///< corners back in the (distorted) image, for drawing
};

/// Maps image pixels to ideal pixels (undistorts when the intrinsics have distortion, scales y by
/// fx/fy).
[[nodiscard]] std::vector<cv::Point2f> to_ideal(std::span<const cv::Point2f> image_points,
                                                const CameraIntrinsics& k);
[[nodiscard]] std::vector<cv::Point2f> from_ideal(std::span<const cv::Point2f> ideal_points,
                                                  const CameraIntrinsics& k);

/// cv::minAreaRect of `image_points` after to_ideal, its long side taken as the axis (the thesis's
/// box; perception uses it only where no bundling point is seen, docs/vision.md compares the two).
/// `point_radius_px` grows both sides by twice that radius: mask pixels stand for unit cells, whose
/// centres lie on average half a pixel inside the true outline, so 0.5 for pixel centres and 0 for
/// exact outline points.
[[nodiscard]] PixelRectangle measure_rectangle(std::span<const cv::Point2f> image_points,
                                               const CameraIntrinsics& k, double point_radius_px);

/// The tightest box of `image_points` (after to_ideal) whose sides run along and across
/// `axis_down_ideal` (unit, ideal pixels): LS and WS of DESIGN 4.3. `point_radius_px` as above.
[[nodiscard]] PixelRectangle measure_along_axis(std::span<const cv::Point2f> image_points,
                                                const CameraIntrinsics& k,
                                                const Eigen::Vector2d& axis_down_ideal,
                                                double point_radius_px);

/// The spikelets' axis (DESIGN 4.3): the unit direction from the bundling point to the centroid of
/// the spikelet silhouette, both in ideal pixels. nullopt when the two coincide.
[[nodiscard]] std::optional<Eigen::Vector2d> spikelet_axis(
    const Eigen::Vector2d& bundling_point_ideal, const Eigen::Vector2d& silhouette_centroid_ideal);
/// AS of an axis pointing down the bunch: its angle from the image's downward vertical, positive
/// when it leans toward the image's left. Beyond (-90, 90] when the axis points above the
/// horizontal.
[[nodiscard]] double axis_angle_deg(const Eigen::Vector2d& axis_down);
/// The axis pointing above the horizontal (AS outside (-90, 90]): no cut can follow it.
[[nodiscard]] bool axis_above_horizontal(const Eigen::Vector2d& axis_down);

/// AS of a direction in the image: (-90, 90], from the vertical, positive leaning right at the top.
[[nodiscard]] double angle_from_vertical_deg(const Eigen::Vector2d& direction);
/// Difference of two AS values as lines (mod 180), in (-90, 90].
[[nodiscard]] double angle_difference_deg(double a_deg, double b_deg);

/// The range sensor that gives the depth of the bundling point.
struct RangeMeasurement {
  double range_m{};  ///< sensor to the bundling point
  Eigen::Vector3d sensor_position_base_m{Eigen::Vector3d::Zero()};  ///< where the sensor sits
  double min_plausible_m{0.3};  ///< closer than this the arm's tool would touch the bunch
  double max_plausible_m{5.0};  ///< farther than this the platform is not at the tree
};

/// The 3-D point on the camera ray through `ideal_px` at `range.range_m` from the sensor (the far
/// intersection of ray and sphere; the camera centre when the sensor sits there). nullopt when the
/// ray misses the sphere or the range is not finite.
[[nodiscard]] std::optional<Eigen::Vector3d> point_on_ray_at_range(
    const Eigen::Vector2d& ideal_px, const CameraIntrinsics& k,
    const Eigen::Isometry3d& base_T_camera, const RangeMeasurement& range);

/// How FD is read from the frame: walking the spikelets' axis from the bundling point, the first
/// place where fruitlet pixels outnumber strand pixels over a window.
struct FirstFruitletParams {
  double window_fraction{
      0.01};  ///< of LS: the window of the count, so one stray fruit does not end it
  int min_window_px{3};
};

/// What the calibrated bundling point reads from the dome of an arched bunch, where the strands
/// rise from the ring and hide it: below the highest spikelet pixel, in slices of 1 cm along the
/// rachis band (centred 1..kDomeSlices cm below it), the spikelet mask's extent to either side of
/// the band's centre line (cm, signed, 0 for an empty slice) and its area (cm^2); then the mask
/// centroid's offsets along and across the band (cm) and the band's angle from the image's vertical
/// (degrees, absolute). How the dome widens below its top says how far below it the ring lies.
inline constexpr int kDomeSlices = 12;
inline constexpr std::size_t kBundlingPointFeatures = 3 * kDomeSlices + 3;
using BundlingPointFeatures = std::array<double, kBundlingPointFeatures>;

/// Where along the spikelets' axis the first fruit pixels lie: the axial distances (cm, from the
/// bundling point) below which these shares of the fruit pixels fall. Beside the crossing they say
/// how the fruit begins (a few fruitlets far ahead of the rest, or a clear front).
inline constexpr std::array<double, 7> kFirstFruitletQuantiles{0.005, 0.01, 0.02, 0.05,
                                                               0.1,   0.2,  0.3};
using FirstFruitletQuantiles = std::array<double, kFirstFruitletQuantiles.size()>;

/// What perception learns from training bunches of one whorl x epoch combination
/// (bench/vision/vision_bench --calibrate, docs/vision.md): never fitted on the bunches it is
/// measured on.
struct ContextCalibration {
  /// The bundling point lies this far along the rachis below the highest spikelet pixel (about
  /// 0.4 cm on broom-shaped 1st-epoch bunches, 8-11 cm where strands arch up from the ring), plus
  /// bundling_point_weights . BundlingPointFeatures.
  double bundling_point_shift_cm{0.0};
  /// FD = scale * the crossing's axial distance + offset + first_fruitlet_quantile_weights . the
  /// fruit's quantiles (FirstFruitletQuantiles).
  double first_fruitlet_scale{1.0};
  double first_fruitlet_offset_cm{0.0};
  BundlingPointFeatures
      bundling_point_weights{};  ///< cm per unit of each feature; all 0: a fixed shift
  FirstFruitletQuantiles first_fruitlet_quantile_weights{};
};

/// The shipped calibration, by (whorl - 1) * 3 + (epoch - 1): calibration_table.cpp, written by
/// vision_bench --calibrate.
extern const std::array<ContextCalibration, 9> kContextCalibration;
/// The index of a combination in a calibration table; nullopt when either is not 1..3.
[[nodiscard]] std::optional<std::size_t> calibration_index(std::optional<int> whorl,
                                                           std::optional<int> epoch);

struct PerceptionParams {
  SegmentationParams segmentation;
  FirstFruitletParams first_fruitlet;
  std::array<ContextCalibration, 9> calibration{kContextCalibration};  ///< by calibration_index
  double min_spikelet_fraction{0.002};  ///< of the image's pixels: fewer means FEW_SPIKELET_PIXELS
  int min_spikelet_pixels{150};
  int border_margin_px{1};  ///< mask this close to the border: CUT_BY_BORDER
};

/// Everything perception reads from one frame.
struct PerceptionInput {
  cv::Mat bgr;       ///< CV_8UC3
  bool grey{false};  ///< the frame came as mono8 (no colour to segment with)
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d base_T_camera{
      Eigen::Isometry3d::Identity()};     ///< camera optical frame in the base frame
  std::optional<RangeMeasurement> range;  ///< nullopt: no sonar, sizes stay in pixels, NO_SONAR
  /// 1..3 each, from the capture context: they select the calibration. nullopt: none is applied
  /// (the service flags such a frame CONTEXT_UNKNOWN).
  std::optional<int> whorl;
  std::optional<int> epoch;
};

/// Task parameters of one frame (FL comes from the sonar, outside perception).
struct PerceptionResult {
  bool found{false};                    ///< a bunch was segmented and a rectangle measured
  double spikelet_length_cm{};          ///< LS
  double spikelet_width_cm{};           ///< WS
  double spikelet_angle_deg{};          ///< AS
  double first_fruitlet_distance_cm{};  ///< FD; 0 with quality::kFirstFruitletUnmeasured
  /// What FD was computed from (cm along the axis from the bundling point; 0 when unmeasured): the
  /// crossing, and the fruit pixels' quantiles.
  double first_fruitlet_crossing_cm{};
  FirstFruitletQuantiles first_fruit_quantiles_cm{};
  /// The spikelets' axis in the ideal image, unit, from the bundling point toward the silhouette's
  /// centroid (the direction along which L is laid off).
  Eigen::Vector2d spikelet_axis_down{0.0, 1.0};
  PixelRectangle rectangle;  ///< the box along the axis; corners_image are its corners in pixels
  Eigen::Vector2d bundling_point_px{Eigen::Vector2d::Zero()};  ///< in the image
  bool bundling_point_from_rachis{false};  ///< false: fallback (top of the rectangle)
  /// What the calibrated bundling point was computed from; all 0 when no calibration applied.
  BundlingPointFeatures bundling_point_features{};
  Eigen::Vector3d bundling_point_base_m{Eigen::Vector3d::Zero()};
  double bundling_depth_m{};  ///< camera-frame z of the bundling point (the cm scale)
  double cm_per_px{};
  std::uint32_t quality_flags{quality::kOk};
  int spikelet_pixels{};
  Segmentation segmentation;
};

[[nodiscard]] PerceptionResult perceive(const PerceptionInput& input,
                                        const PerceptionParams& params = {});

/// Sides in ideal pixels to cm at the given depth (the same conversion for estimates and
/// references).
[[nodiscard]] double pixels_to_cm(double pixels, double depth_m, const CameraIntrinsics& k);

}  // namespace datethin::vision
