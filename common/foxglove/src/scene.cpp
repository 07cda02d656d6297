#include "datethin/foxglove/scene.hpp"

#include "schema_parts.hpp"

#include <string>

namespace datethin::foxglove {

namespace {

using nlohmann::json;
using namespace schema_parts;

json xyz(const char* title) {
  return object(title, {{"x", number()}, {"y", number()}, {"z", number()}});
}
json pose_schema() {
  return object("foxglove.Pose",
                {{"position", xyz("foxglove.Vector3")},
                 {"orientation",
                  object("foxglove.Quaternion",
                         {{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}})}});
}
// Built once, on first use.
const std::string& scene_update_text() {
  static const std::string text = [] {
    const json line = object("foxglove.LinePrimitive",
                             {{"type", {{"type", "integer"}, {"minimum", 0}, {"maximum", 2}}},
                              {"pose", pose_schema()},
                              {"thickness", number()},
                              {"scale_invariant", {{"type", "boolean"}}},
                              {"points", array_of(xyz("foxglove.Point3"))},
                              {"color", color_schema()},
                              {"colors", array_of(color_schema())},
                              {"indices", array_of({{"type", "integer"}})}});
    const json sphere = object(
        "foxglove.SpherePrimitive",
        {{"pose", pose_schema()}, {"size", xyz("foxglove.Vector3")}, {"color", color_schema()}});
    const json key_value = object("foxglove.KeyValuePair",
                                  {{"key", {{"type", "string"}}}, {"value", {{"type", "string"}}}});
    const json entity = object("foxglove.SceneEntity", {{"timestamp", time_schema()},
                                                        {"frame_id", {{"type", "string"}}},
                                                        {"id", {{"type", "string"}}},
                                                        {"lifetime", time_schema()},
                                                        {"frame_locked", {{"type", "boolean"}}},
                                                        {"metadata", array_of(key_value)},
                                                        {"lines", array_of(line)},
                                                        {"spheres", array_of(sphere)}});
    const json deletion = object("foxglove.SceneEntityDeletion", {{"timestamp", time_schema()},
                                                                  {"type", {{"type", "integer"}}},
                                                                  {"id", {{"type", "string"}}}});
    return object("foxglove.SceneUpdate",
                  {{"deletions", array_of(deletion)}, {"entities", array_of(entity)}})
        .dump();
  }();
  return text;
}

json rgba(double r, double g, double b, double a = 1.0) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}
json point3(const Point3& p) {
  return {{"x", p.x_m}, {"y", p.y_m}, {"z", p.z_m}};
}
json identity_pose(const Point3& at = {}) {
  return {{"position", point3(at)}, {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}};
}
constexpr int kLineStrip = 0;  // LineType

json line_strip(const std::vector<Point3>& points, const json& c) {
  json list = json::array();
  for (const Point3& p : points) list.push_back(point3(p));
  return {{"type", kLineStrip},      {"pose", identity_pose()},   {"thickness", 3.0},
          {"scale_invariant", true}, {"points", std::move(list)}, {"color", c},
          {"colors", json::array()}, {"indices", json::array()}};
}

json entity(const ToolPaths& p, const char* id, json lines, json spheres) {
  return {{"timestamp", timestamp(p.time_ns)},
          {"frame_id", p.frame_id},
          {"id", id},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}},
          {"frame_locked", false},
          {"metadata", json::array({{{"key", "task_id"}, {"value", std::to_string(p.task_id)}}})},
          {"arrows", json::array()},
          {"cubes", json::array()},
          {"spheres", std::move(spheres)},
          {"cylinders", json::array()},
          {"lines", std::move(lines)},
          {"triangles", json::array()},
          {"texts", json::array()},
          {"models", json::array()}};
}

}  // namespace

Schema scene_update_schema() {
  return {"foxglove.SceneUpdate", "jsonschema", scene_update_text()};
}

json tool_paths_message(const ToolPaths& paths) {
  constexpr double kGoalDiameterM = 0.02;
  json spheres = json::array();
  if (paths.goal) {
    spheres.push_back(
        {{"pose", identity_pose(*paths.goal)},
         {"size", {{"x", kGoalDiameterM}, {"y", kGoalDiameterM}, {"z", kGoalDiameterM}}},
         {"color", rgba(1.0, 0.1, 0.1)}});
  }
  json planned =
      entity(paths, "planned", json::array({line_strip(paths.planned, rgba(0.2, 0.5, 1.0, 0.8))}),
             std::move(spheres));
  json executed =
      entity(paths, "executed", json::array({line_strip(paths.executed, rgba(0.1, 0.8, 0.2))}),
             json::array());
  return {{"deletions", json::array()},
          {"entities", json::array({std::move(planned), std::move(executed)})}};
}

}  // namespace datethin::foxglove
