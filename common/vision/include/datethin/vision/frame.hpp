#pragma once
// Camera frames as perception sees them: encodings, intrinsics, and decoding of the pixel bytes of
// a CameraFrame into a bgr8 image, with a reason a person can act on when the bytes are wrong.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace datethin::vision {

/// The encodings of CameraFrame (idl ImageEncoding, same order).
enum class Encoding { bgr8, mono8, png, jpeg };
[[nodiscard]] std::string_view to_string(Encoding encoding);

/// Pinhole intrinsics; distortion is plumb-bob (k1, k2, p1, p2, k3), zeros for synthetic frames.
struct CameraIntrinsics {
  double fx_px{};
  double fy_px{};
  double cx_px{};
  double cy_px{};
  std::array<double, 5> distortion{};
  [[nodiscard]] bool has_distortion() const;
};

/// Limits of what a frame may be; anything outside is refused before any pixel is touched.
struct FrameLimits {
  int max_width_px{4096};
  int max_height_px{4096};
  int min_side_px{16};  ///< smaller frames cannot hold a bunch worth measuring
};

/// A frame's declared layout and its bytes (not owned).
struct FrameView {
  std::span<const std::uint8_t> bytes;
  int width_px{};
  int height_px{};
  Encoding encoding{Encoding::bgr8};
};

/// Whether a bgr8 frame's pixels may be used where they lie.
enum class PixelOwnership {
  copy,    ///< always an image of its own: the result outlives the sample it came from
  borrow,  ///< bgr8 is viewed in place (`borrowed` set): valid only while the bytes are; read only
};

/// The decoded image (CV_8UC3 bgr8; mono8 is expanded to three equal channels, `was_mono` set) or,
/// when `error` is not empty, why the bytes were refused.
struct DecodedFrame {
  cv::Mat bgr;
  bool was_mono{false};
  bool borrowed{false};  ///< `bgr` views the frame's bytes (PixelOwnership::borrow and bgr8)
  std::string error;
  [[nodiscard]] bool ok() const { return error.empty(); }
};

/// Checks the declared size against `limits`, then decodes: bgr8 and mono8 must hold exactly
/// width x height x channels bytes; png and jpeg must decode, and to the declared width x height.
[[nodiscard]] DecodedFrame decode_frame(const FrameView& frame, const FrameLimits& limits = {},
                                        PixelOwnership ownership = PixelOwnership::copy);

/// Checks intrinsics: finite, positive focal lengths, principal point inside a generous margin of
/// the image. Returns an empty string when they are usable.
[[nodiscard]] std::string check_intrinsics(const CameraIntrinsics& intrinsics, int width_px,
                                           int height_px);

}  // namespace datethin::vision
