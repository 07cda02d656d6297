#include "datethin/dds/contract.hpp"

#include <algorithm>
#include <array>
#include <sstream>

namespace datethin::dds {

namespace {

// Recordings made before they stored their contract (all of them until the contract gained FD)
// are read as that older contract: these are the fields it lacked, named in the refusal.
struct AddedSinceUndescribed {
  std::string_view topic;
  std::string_view fields;
};
constexpr std::array kAddedSinceUndescribed{
    AddedSinceUndescribed{"TaskParameters",
                          "first_fruitlet_distance_cm, bundling_point_px, box_corners_px"},
    AddedSinceUndescribed{"MetaParameters", "fixed_length_cm"},
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

// Items of `a` not in `b`, in a's order.
std::vector<std::string> minus(const std::vector<std::string>& a,
                               const std::vector<std::string>& b) {
  std::vector<std::string> out;
  for (const auto& x : a) {
    if (std::find(b.begin(), b.end(), x) == b.end()) out.push_back(x);
  }
  return out;
}

}  // namespace

std::string contract_text(const TopicTypeInfo& type) {
  std::string out;
  for (const auto& path : type.field_paths()) out += (out.empty() ? "" : ",") + path;
  return out;
}

std::optional<std::string> contract_mismatch(const TopicTypeInfo& type,
                                             const std::optional<std::string>& recorded) {
  if (!recorded) {
    for (const auto& added : kAddedSinceUndescribed) {
      if (added.topic == type.name) {
        return std::string(type.name) +
               " is of the older contract (the recording stores no field list): it lacks " +
               std::string(added.fields);
      }
    }
    return std::nullopt;
  }
  const auto now = type.field_paths();
  const auto then = split(*recorded);
  if (then == now) return std::nullopt;
  const auto missing = minus(now, then);
  const auto extra = minus(then, now);
  std::string why = std::string(type.name) + " was recorded with another contract:";
  if (!missing.empty()) why += " it lacks " + join(missing);
  if (!extra.empty())
    why += std::string(missing.empty() ? "" : ";") + " it has " + join(extra) +
           " that this build has not";
  if (missing.empty() && extra.empty()) why += " its fields are in another order";
  return why;
}

void require_contract(const std::string& file, const std::vector<std::string>& recorded_topics,
                      const std::function<std::optional<std::string>(const std::string&)>& meta) {
  std::vector<std::string> problems;
  for (const auto& topic : recorded_topics) {
    const auto* type = find_topic_type(topic);
    if (!type) continue;  // not in this build's contract: the readers skip it
    if (auto why = contract_mismatch(*type, meta(std::string(kContractMetaPrefix) + topic))) {
      problems.push_back(std::move(*why));
    }
  }
  if (problems.empty()) return;
  std::string text = "recording " + file +
                     " was made with a contract other than this build's and cannot be read: ";
  for (std::size_t i = 0; i < problems.size(); ++i) text += (i ? "; " : "") + problems[i];
  throw ContractError(text + " (record it again with this build)");
}

}  // namespace datethin::dds
