#pragma once
// Where live frames come from: a directory of image files (in file-name order), a video file or a
// camera device (OpenCV VideoCapture). Pure C++ on OpenCV, no DDS.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace datethin::live {

/// How frames go on the wire. `as_file`: image files that are PNG or JPEG keep their bytes (no
/// re-encoding), everything else is sent as bgr8.
enum class WireEncoding { as_file, bgr8, mono8, png, jpeg };
[[nodiscard]] std::optional<WireEncoding> wire_encoding_from_string(const std::string& name);

/// One captured frame, ready for a CameraFrame: `bytes` in `encoding` (the IDL's order: bgr8,
/// mono8, png, jpeg), and its size.
struct CapturedFrame {
  std::vector<std::uint8_t> bytes;
  int encoding{0};  ///< 0 bgr8, 1 mono8, 2 png, 3 jpeg (datethin_ImageEncoding)
  int width_px{};
  int height_px{};
  std::string origin;  ///< file name, or "frame N" of a video or device
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame; nullopt at the end (directory or video exhausted, device closed). A file that
  /// does not decode is skipped: `skipped` says which and why.
  virtual std::optional<CapturedFrame> next() = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  std::vector<std::string> skipped;
};

/// Image files (png, jpg, jpeg, bmp, tif, tiff, ppm, pgm, pnm, webp) directly in `dir`, sorted by
/// name. Throws std::runtime_error when the directory is missing or holds no image file.
[[nodiscard]] std::unique_ptr<FrameSource> open_image_directory(const std::filesystem::path& dir,
                                                                WireEncoding encoding);
/// A video file. Throws std::runtime_error when OpenCV cannot open it.
[[nodiscard]] std::unique_ptr<FrameSource> open_video(const std::string& path,
                                                      WireEncoding encoding);
/// A camera: a device index ("0") or a device path ("/dev/video0"). Throws when it cannot be
/// opened.
[[nodiscard]] std::unique_ptr<FrameSource> open_device(const std::string& device,
                                                       WireEncoding encoding);

/// Encodes a decoded bgr8 image for the wire (as_file means bgr8 here).
[[nodiscard]] CapturedFrame encode_frame(const cv::Mat& bgr, WireEncoding encoding,
                                         std::string origin);

}  // namespace datethin::live
