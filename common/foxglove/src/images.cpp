#include "datethin/foxglove/images.hpp"

#include "datethin/runtime/base64.hpp"
#include "schema_parts.hpp"

#include <algorithm>

namespace datethin::foxglove {

namespace {

using nlohmann::json;
using namespace schema_parts;

std::string dumped(const json& j) {
  return j.dump();
}

// Built once, on first use.
const std::string& compressed_image_text() {
  static const std::string text =
      dumped(object("foxglove.CompressedImage", {{"timestamp", time_schema()},
                                                 {"frame_id", {{"type", "string"}}},
                                                 {"data", bytes_schema()},
                                                 {"format", {{"type", "string"}}}}));
  return text;
}

// Built once, on first use.
const std::string& raw_image_text() {
  static const std::string text =
      dumped(object("foxglove.RawImage", {{"timestamp", time_schema()},
                                          {"frame_id", {{"type", "string"}}},
                                          {"width", {{"type", "integer"}, {"minimum", 0}}},
                                          {"height", {{"type", "integer"}, {"minimum", 0}}},
                                          {"encoding", {{"type", "string"}}},
                                          {"step", {{"type", "integer"}, {"minimum", 0}}},
                                          {"data", bytes_schema()}}));
  return text;
}

// Built once, on first use.
const std::string& image_annotations_text() {
  static const std::string text = dumped(object(
      "foxglove.ImageAnnotations",
      {{"circles",
        array_of(object("foxglove.CircleAnnotation", {{"timestamp", time_schema()},
                                                      {"position", point2_schema()},
                                                      {"diameter", number()},
                                                      {"thickness", number()},
                                                      {"fill_color", color_schema()},
                                                      {"outline_color", color_schema()}}))},
       {"points", array_of(object("foxglove.PointsAnnotation",
                                  {{"timestamp", time_schema()},
                                   {"type", {{"type", "integer"}, {"minimum", 0}, {"maximum", 4}}},
                                   {"points", array_of(point2_schema())},
                                   {"outline_color", color_schema()},
                                   {"outline_colors", array_of(color_schema())},
                                   {"fill_color", color_schema()},
                                   {"thickness", number()}}))},
       {"texts",
        array_of(object("foxglove.TextAnnotation", {{"timestamp", time_schema()},
                                                    {"position", point2_schema()},
                                                    {"text", {{"type", "string"}}},
                                                    {"font_size", number()},
                                                    {"text_color", color_schema()},
                                                    {"background_color", color_schema()}}))}}));
  return text;
}

json color(double r, double g, double b, double a = 1.0) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}
json point(const PixelPoint& p) {
  return {{"x", p.x_px}, {"y", p.y_px}};
}
constexpr int kLineLoop = 2;  // PointsAnnotationType

json circle(const json& t, const PixelPoint& at, const json& outline) {
  return {{"timestamp", t},   {"position", point(at)},           {"diameter", 12.0},
          {"thickness", 3.0}, {"fill_color", color(0, 0, 0, 0)}, {"outline_color", outline}};
}
json label(const json& t, const PixelPoint& at, const char* text, const json& colour) {
  return {{"timestamp", t},       {"position", {{"x", at.x_px + 10.0}, {"y", at.y_px - 10.0}}},
          {"text", text},         {"font_size", 14.0},
          {"text_color", colour}, {"background_color", color(0, 0, 0, 0.5)}};
}

std::uint32_t bytes_per_pixel(std::string_view encoding) {
  if (encoding == "mono8") return 1;
  if (encoding == "rgba8" || encoding == "bgra8") return 4;
  return 3;  // bgr8, rgb8
}

}  // namespace

Schema compressed_image_schema() {
  return {"foxglove.CompressedImage", "jsonschema", compressed_image_text()};
}
Schema raw_image_schema() {
  return {"foxglove.RawImage", "jsonschema", raw_image_text()};
}
Schema image_annotations_schema() {
  return {"foxglove.ImageAnnotations", "jsonschema", image_annotations_text()};
}

json timestamp(std::int64_t time_ns) {
  const std::int64_t t = std::max<std::int64_t>(time_ns, 0);
  return {{"sec", t / 1000000000}, {"nsec", t % 1000000000}};
}

bool is_compressed(std::string_view encoding) {
  return encoding == "png" || encoding == "jpeg";
}

json image_message(const Image& image) {
  json m{{"timestamp", timestamp(image.time_ns)},
         {"frame_id", image.frame_id},
         {"data", runtime::base64_encode(image.data)}};
  if (is_compressed(image.encoding)) {
    m["format"] = image.encoding;
    return m;
  }
  m["width"] = image.width_px;
  m["height"] = image.height_px;
  m["encoding"] = image.encoding;
  m["step"] = image.width_px * bytes_per_pixel(image.encoding);
  return m;
}

json annotations_message(const Annotations& a) {
  const json t = timestamp(a.time_ns);
  const json box_colour = color(0.1, 0.9, 0.2), bundling_colour = color(1.0, 0.8, 0.0),
             cut_colour = color(1.0, 0.1, 0.1);
  json points = json::array(), circles = json::array(), texts = json::array();
  if (!a.box.empty()) {
    json corners = json::array();
    for (const PixelPoint& p : a.box) corners.push_back(point(p));
    points.push_back({{"timestamp", t},
                      {"type", kLineLoop},
                      {"points", corners},
                      {"outline_color", box_colour},
                      {"outline_colors", json::array()},
                      {"fill_color", color(0, 0, 0, 0)},
                      {"thickness", 2.0}});
  }
  if (a.bundling_point) {
    circles.push_back(circle(t, *a.bundling_point, bundling_colour));
    texts.push_back(label(t, *a.bundling_point, "bundling point", bundling_colour));
  }
  if (a.cut_point) {
    circles.push_back(circle(t, *a.cut_point, cut_colour));
    texts.push_back(label(t, *a.cut_point, "cut", cut_colour));
  }
  return {{"circles", circles}, {"points", points}, {"texts", texts}};
}

}  // namespace datethin::foxglove
