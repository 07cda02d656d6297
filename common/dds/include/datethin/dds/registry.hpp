#pragma once
// Every topic type, type-erased, for tools that handle topics by name (recorder, topic tool).

#include "datethin/dds/qos.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace datethin::dds {

struct TopicTypeInfo {
  std::string_view name;
  const dds_topic_descriptor_t* descriptor;
  QosProfile profile;
  std::size_t sample_size;
  nlohmann::json (*to_json)(const void* sample);
  // `sample` must be zeroed memory of sample_size bytes; free it with dds_sample_free.
  void (*from_json)(const nlohmann::json& j, void* sample);
  std::vector<std::string> (*field_paths)();  // contract.hpp
};

std::span<const TopicTypeInfo> topic_types();
const TopicTypeInfo* find_topic_type(std::string_view name);  // nullptr when unknown

}  // namespace datethin::dds
