#pragma once
// Camera frames and what perception found in them, as Foxglove's image types (JSON encoding), so
// Foxglove's Image panel shows the frame with the box, the bundling point and the cut point on it.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace datethin::foxglove {

// A schema as a channel announces it: the type's name, its encoding and its text.
struct Schema {
  std::string_view name;      // "foxglove.CompressedImage"
  std::string_view encoding;  // "jsonschema"
  std::string_view text;
};
[[nodiscard]] Schema compressed_image_schema();
[[nodiscard]] Schema raw_image_schema();
[[nodiscard]] Schema image_annotations_schema();

// Foxglove's time: seconds and nanoseconds (negative times clamp to 0).
[[nodiscard]] nlohmann::json timestamp(std::int64_t time_ns);

struct Image {
  std::int64_t time_ns = 0;
  std::string frame_id;  // the camera
  std::string encoding;  // "bgr8", "rgb8", "mono8" (raw) or "png", "jpeg" (compressed)
  std::uint32_t width_px = 0, height_px = 0;
  std::span<const std::uint8_t> data;
};
// True for encodings a CompressedImage carries (png, jpeg).
[[nodiscard]] bool is_compressed(std::string_view encoding);
// The image as a foxglove.CompressedImage (png, jpeg) or foxglove.RawImage message; which one
// is_compressed() says. Raw images carry step = width x bytes per pixel.
[[nodiscard]] nlohmann::json image_message(const Image& image);

struct PixelPoint {
  double x_px = 0.0, y_px = 0.0;  // from the top-left pixel's corner, x right, y down
};
struct Annotations {
  std::int64_t time_ns = 0;     // the annotated frame's time: the Image panel pairs them by it
  std::vector<PixelPoint> box;  // the spikelets' box (a closed polygon), empty when none
  std::optional<PixelPoint> bundling_point;
  std::optional<PixelPoint> cut_point;
};
// A foxglove.ImageAnnotations message: the box as a line loop, the bundling point and the cut
// point as circles, each with a label.
[[nodiscard]] nlohmann::json annotations_message(const Annotations& a);

}  // namespace datethin::foxglove
