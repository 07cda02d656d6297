#include "datethin/dds/json.hpp"
#include "datethin/dds/contract.hpp"

#include "datethin/dds/registry.hpp"
#include "datethin/runtime/base64.hpp"

#include <array>
#include <stdexcept>

namespace datethin::dds {
std::string base64_encode(std::span<const std::uint8_t> bytes) {
  return runtime::base64_encode(bytes);
}

std::vector<std::uint8_t> base64_decode(std::string_view text) {
  try {
    return runtime::base64_decode(text);
  } catch (const std::invalid_argument& e) {
    throw JsonError(e.what());
  }
}

namespace {
template <class T>
TopicTypeInfo info_for() {
  return TopicTypeInfo{
      TopicTraits<T>::name,
      TopicTraits<T>::descriptor(),
      TopicTraits<T>::profile,
      sizeof(T),
      [](const void* s) { return to_json(*static_cast<const T*>(s)); },
      [](const nlohmann::json& j, void* s) { from_json(j, *static_cast<T*>(s)); },
      &field_paths<T>,
  };
}

template <class... Ts>
std::array<TopicTypeInfo, sizeof...(Ts)> make_table(std::tuple<Ts...>*) {
  return {info_for<Ts>()...};
}
}  // namespace

std::span<const TopicTypeInfo> topic_types() {
  static const auto table = make_table(static_cast<AllTopicTypes*>(nullptr));
  return table;
}

const TopicTypeInfo* find_topic_type(std::string_view name) {
  for (const auto& t : topic_types()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

}  // namespace datethin::dds
