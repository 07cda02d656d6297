#pragma once
// Which contract a recording was made with. The recorder stores, per topic, the type's leaf fields
// with their types (meta key "contract.<Topic>"); play, export and the report compare them with
// this build's and refuse a recording whose samples would decode into other fields, naming what
// is missing, rather than reading shifted bytes as numbers.

#include "datethin/dds/json.hpp"
#include "datethin/dds/registry.hpp"

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace datethin::dds {

class ContractError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::string_view kContractMetaPrefix = "contract.";

namespace detail {

template <class F>
std::string type_tag() {
  if constexpr (std::is_same_v<F, bool>)
    return "bool";
  else if constexpr (NamedEnum<F>)
    return "enum";
  else if constexpr (std::is_same_v<F, double>)
    return "f64";
  else if constexpr (std::is_same_v<F, float>)
    return "f32";
  else if constexpr (std::is_integral_v<F>)
    return (std::is_signed_v<F> ? "i" : "u") + std::to_string(8 * sizeof(F));
  else
    return "?";
}

// Collects "path:type" for every leaf, in IDL order.
struct FieldPathVisitor {
  std::string prefix;
  std::vector<std::string>& out;
  template <class F>
  void operator()(const char* name, const F& f) {
    leaf(prefix + name, f);
  }
  template <class F>
  void leaf(const std::string& path, const F& f) {
    if constexpr (IsCharArray<F>::value) {
      out.push_back(path + ":string<" + std::to_string(sizeof(F) - 1) + ">");
    } else if constexpr (std::is_array_v<F>) {
      leaf(path + "[" + std::to_string(std::extent_v<F>) + "]", f[0]);
    } else if constexpr (DdsSequence<F>) {
      const SequenceElement<F> element{};
      leaf(path + "[]", element);
    } else if constexpr (HasFields<const F>) {
      FieldPathVisitor inner{path + ".", out};
      visit_fields(inner, f);
    } else {
      out.push_back(path + ":" + type_tag<F>());
    }
  }
};

}  // namespace detail

// The leaf fields of T with their types: "header.producer:string<64>",
// "box_corners_px[4].u_px:f64", "spikelets[].fruitlets[].radius_m:f64".
template <class T>
std::vector<std::string> field_paths() {
  std::vector<std::string> out;
  const T sample{};
  detail::FieldPathVisitor v{"", out};
  visit_fields(v, sample);
  return out;
}

// What the recorder stores for a topic: its field paths joined by ','.
std::string contract_text(const TopicTypeInfo& type);

// Why samples of `type` recorded under `recorded` (the stored text; nullopt when the recording
// stores none, i.e. it was made before recordings carried their contract) cannot be read by this
// build; nullopt when they can.
std::optional<std::string> contract_mismatch(const TopicTypeInfo& type,
                                             const std::optional<std::string>& recorded);

// Throws ContractError naming the file and, per topic, what differs, when a topic of
// `recorded_topics` (those holding samples) was recorded with another contract. `meta` reads
// the recording's meta table.
void require_contract(const std::string& file, const std::vector<std::string>& recorded_topics,
                      const std::function<std::optional<std::string>(const std::string&)>& meta);

// The same for a recording file (recording::Reader: topics() with counts, meta(key)), checking
// the topics that hold samples.
template <class Recording>
void require_contract(const Recording& recording, const std::string& file) {
  std::vector<std::string> recorded;
  for (const auto& t : recording.topics()) {
    if (t.count > 0) recorded.push_back(t.name);
  }
  require_contract(file, recorded, [&](const std::string& key) { return recording.meta(key); });
}

}  // namespace datethin::dds
