#pragma once
// JSON Schema pieces for Foxglove's types (Foxglove's field names and meanings, docs.foxglove.dev),
// shared by the image and scene schemas.

#include <nlohmann/json.hpp>

#include <utility>

namespace datethin::foxglove::schema_parts {

inline nlohmann::json number() {
  return {{"type", "number"}};
}
inline nlohmann::json time_schema() {
  return {{"type", "object"},
          {"properties",
           {{"sec", {{"type", "integer"}, {"minimum", 0}}},
            {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}}};
}
inline nlohmann::json point2_schema() {
  return {{"type", "object"}, {"properties", {{"x", number()}, {"y", number()}}}};
}
inline nlohmann::json color_schema() {
  return {{"type", "object"},
          {"properties", {{"r", number()}, {"g", number()}, {"b", number()}, {"a", number()}}}};
}
inline nlohmann::json bytes_schema() {
  return {{"type", "string"}, {"contentEncoding", "base64"}};
}
inline nlohmann::json array_of(nlohmann::json items) {
  return {{"type", "array"}, {"items", std::move(items)}};
}
inline nlohmann::json object(const char* title, nlohmann::json properties) {
  return {{"title", title}, {"type", "object"}, {"properties", std::move(properties)}};
}

}  // namespace datethin::foxglove::schema_parts
