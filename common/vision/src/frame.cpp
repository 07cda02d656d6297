#include "datethin/vision/frame.hpp"

#include <cmath>
#include <optional>
#include <utility>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace datethin::vision {

std::string_view to_string(Encoding encoding) {
  switch (encoding) {
    case Encoding::bgr8:
      return "bgr8";
    case Encoding::mono8:
      return "mono8";
    case Encoding::png:
      return "png";
    case Encoding::jpeg:
      return "jpeg";
  }
  return "unknown";
}

bool CameraIntrinsics::has_distortion() const {
  for (const double k : distortion) {
    if (k != 0.0) return true;
  }
  return false;
}

namespace {

std::string size_text(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

// PNG and JPEG start with fixed signatures; checking them first gives a clearer reason than
// "does not decode" when a frame is labelled with the wrong encoding.
bool has_signature(std::span<const std::uint8_t> bytes, Encoding encoding) {
  if (encoding == Encoding::png) {
    static constexpr std::array<std::uint8_t, 8> png{0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    return bytes.size() >= png.size() && std::equal(png.begin(), png.end(), bytes.begin());
  }
  return bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
}

// A PNG's IHDR (bytes 16..23, big-endian) holds its size: checking it before decoding keeps a
// small file that declares a huge image from allocating gigabytes.
std::optional<std::pair<std::uint32_t, std::uint32_t>> png_size(
    std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 24) return std::nullopt;
  const auto be32 = [&](std::size_t i) {
    return (static_cast<std::uint32_t>(bytes[i]) << 24U) |
           (static_cast<std::uint32_t>(bytes[i + 1]) << 16U) |
           (static_cast<std::uint32_t>(bytes[i + 2]) << 8U) |
           static_cast<std::uint32_t>(bytes[i + 3]);
  };
  return std::make_pair(be32(16), be32(20));
}

// A JPEG's size from its first SOFn segment (baseline, progressive, lossless, arithmetic), read
// before decoding for the same reason as png_size: OpenCV allocates the image the header declares
// (up to 2^30 pixels) before it finds the data missing, so 700 bytes declaring 32768 x 32768 took
// 3 GB (reproduced with fuzz/frame_perception: out-of-memory).
std::optional<std::pair<std::uint32_t, std::uint32_t>> jpeg_size(
    std::span<const std::uint8_t> bytes) {
  std::size_t i = 2;  // after SOI
  while (i + 4 <= bytes.size()) {
    if (bytes[i] != 0xFF) return std::nullopt;  // not at a marker: corrupt
    const std::uint8_t marker = bytes[i + 1];
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
      i += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) return std::nullopt;  // EOI or scan data before any SOF
    const std::size_t length = (static_cast<std::size_t>(bytes[i + 2]) << 8U) | bytes[i + 3];
    if (length < 2) return std::nullopt;
    const bool sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (length < 7 || i + 9 > bytes.size()) return std::nullopt;
      const std::uint32_t height = (static_cast<std::uint32_t>(bytes[i + 5]) << 8U) | bytes[i + 6];
      const std::uint32_t width = (static_cast<std::uint32_t>(bytes[i + 7]) << 8U) | bytes[i + 8];
      return std::make_pair(width, height);
    }
    i += 2 + length;
  }
  return std::nullopt;
}

// Whether the bytes end with EOI (FF D9), allowing zero padding after it.
bool has_jpeg_end(std::span<const std::uint8_t> bytes) {
  std::size_t n = bytes.size();
  while (n > 0 && bytes[n - 1] == 0x00) --n;
  return n >= 4 && bytes[n - 2] == 0xFF && bytes[n - 1] == 0xD9;
}

}  // namespace

namespace {

// bgr8 or mono8: the bytes are the pixels.
void decode_raw(const FrameView& frame, PixelOwnership ownership, DecodedFrame& out) {
  const int w = frame.width_px;
  const int h = frame.height_px;
  const auto pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const std::size_t channels = frame.encoding == Encoding::bgr8 ? 3 : 1;
  if (frame.bytes.size() != pixels * channels) {
    out.error = std::string(to_string(frame.encoding)) + " frame " + size_text(w, h) + " needs " +
                std::to_string(pixels * channels) + " bytes, got " +
                std::to_string(frame.bytes.size());
    return;
  }
  // cv::Mat over const bytes: the data is only read, then copied or converted, or handed out
  // as a borrowed view that the caller promises not to write through.
  const cv::Mat view(h, w, channels == 3 ? CV_8UC3 : CV_8UC1,
                     const_cast<std::uint8_t*>(frame.bytes.data()));
  if (channels == 3 && ownership == PixelOwnership::borrow) {
    out.bgr = view;
    out.borrowed = true;
  } else if (channels == 3) {
    out.bgr = view.clone();
  } else {
    cv::cvtColor(view, out.bgr, cv::COLOR_GRAY2BGR);
    out.was_mono = true;
  }
}

// Why a PNG or JPEG must not be decoded (its signature, header or end), or empty to go on.
std::string compressed_header_error(const FrameView& frame) {
  const int w = frame.width_px;
  const int h = frame.height_px;
  if (frame.bytes.empty()) return std::string(to_string(frame.encoding)) + " frame has no bytes";
  if (!has_signature(frame.bytes, frame.encoding)) {
    return std::string(to_string(frame.encoding)) + " frame does not start with a " +
           std::string(to_string(frame.encoding)) + " signature (" +
           std::to_string(frame.bytes.size()) + " bytes)";
  }
  const auto header =
      frame.encoding == Encoding::png ? png_size(frame.bytes) : jpeg_size(frame.bytes);
  const std::string name(to_string(frame.encoding));
  if (!header) {
    return name + " frame does not decode (" + std::to_string(frame.bytes.size()) + " bytes, no " +
           (frame.encoding == Encoding::png ? "header" : "SOF header") + ")";
  }
  if (frame.encoding == Encoding::jpeg && !has_jpeg_end(frame.bytes)) {
    // libjpeg fills a truncated scan with grey and only warns: refuse it here instead.
    return "jpeg frame is truncated (" + std::to_string(frame.bytes.size()) +
           " bytes, no end-of-image marker)";
  }
  if (header->first != static_cast<std::uint32_t>(w) ||
      header->second != static_cast<std::uint32_t>(h)) {
    return name + " frame header says " + std::to_string(header->first) + "x" +
           std::to_string(header->second) + ", declared " + size_text(w, h);
  }
  return {};
}

// An 8-bit BGR image from what imdecode gave.
void to_bgr8(cv::Mat& decoded, Encoding encoding, DecodedFrame& out) {
  if (decoded.depth() != CV_8U) {
    // 16-bit PNGs: scale to 8 bits rather than refuse; perception works on 8-bit colour.
    decoded.convertTo(decoded, CV_8U, decoded.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  }
  switch (decoded.channels()) {
    case 1:
      cv::cvtColor(decoded, out.bgr, cv::COLOR_GRAY2BGR);
      out.was_mono = true;
      break;
    case 3:
      out.bgr = decoded;
      break;
    case 4:
      cv::cvtColor(decoded, out.bgr, cv::COLOR_BGRA2BGR);
      break;
    default:
      out.error = std::string(to_string(encoding)) + " frame has " +
                  std::to_string(decoded.channels()) + " channels";
      break;
  }
}

void decode_compressed(const FrameView& frame, DecodedFrame& out) {
  const int w = frame.width_px;
  const int h = frame.height_px;
  if (std::string error = compressed_header_error(frame); !error.empty()) {
    out.error = std::move(error);
    return;
  }
  const cv::Mat buffer(1, static_cast<int>(frame.bytes.size()), CV_8UC1,
                       const_cast<std::uint8_t*>(frame.bytes.data()));
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    out.error = std::string(to_string(frame.encoding)) + " frame does not decode: " + e.what();
    return;
  }
  if (decoded.empty()) {
    out.error = std::string(to_string(frame.encoding)) + " frame does not decode (" +
                std::to_string(frame.bytes.size()) + " bytes, truncated or corrupt)";
    return;
  }
  if (decoded.cols != w || decoded.rows != h) {
    out.error = std::string(to_string(frame.encoding)) + " frame decodes to " +
                size_text(decoded.cols, decoded.rows) + ", declared " + size_text(w, h);
    return;
  }
  to_bgr8(decoded, frame.encoding, out);
}

}  // namespace

DecodedFrame decode_frame(const FrameView& frame, const FrameLimits& limits,
                          PixelOwnership ownership) {
  DecodedFrame out;
  const int w = frame.width_px;
  const int h = frame.height_px;
  if (w < limits.min_side_px || h < limits.min_side_px || w > limits.max_width_px ||
      h > limits.max_height_px) {
    out.error = "impossible frame size " + size_text(w, h) + " (allowed " +
                std::to_string(limits.min_side_px) + ".." + std::to_string(limits.max_width_px) +
                " x " + std::to_string(limits.min_side_px) + ".." +
                std::to_string(limits.max_height_px) + ")";
    return out;
  }
  switch (frame.encoding) {
    case Encoding::bgr8:
    case Encoding::mono8:
      decode_raw(frame, ownership, out);
      return out;
    case Encoding::png:
    case Encoding::jpeg:
      decode_compressed(frame, out);
      return out;
  }
  out.error = "unknown encoding " + std::to_string(static_cast<int>(frame.encoding));
  return out;
}

std::string check_intrinsics(const CameraIntrinsics& k, int width_px, int height_px) {
  for (const double v : {k.fx_px, k.fy_px, k.cx_px, k.cy_px}) {
    if (!std::isfinite(v)) return "intrinsics are not finite";
  }
  for (const double v : k.distortion) {
    if (!std::isfinite(v)) return "distortion coefficients are not finite";
  }
  if (k.fx_px <= 1.0 || k.fy_px <= 1.0) return "focal length must be > 1 px";
  // A principal point far outside the image means wrong units or a wrong camera.
  if (k.cx_px < -width_px || k.cx_px > 2.0 * width_px || k.cy_px < -height_px ||
      k.cy_px > 2.0 * height_px) {
    return "principal point (" + std::to_string(k.cx_px) + ", " + std::to_string(k.cy_px) +
           ") far outside the " + std::to_string(width_px) + "x" + std::to_string(height_px) +
           " image";
  }
  return {};
}

}  // namespace datethin::vision
