#include "bridge_protocol.hpp"

#include <nlohmann/json.hpp>

namespace datethin::bridge {

std::string server_info_json(const std::string& name, const std::string& session_id) {
  return nlohmann::json{{"op", "serverInfo"},
                        {"name", name},
                        {"capabilities", nlohmann::json::array()},
                        {"metadata", nlohmann::json::object()},
                        {"sessionId", session_id}}
      .dump();
}

std::string advertise_json(const std::vector<Channel>& channels) {
  nlohmann::json list = nlohmann::json::array();
  for (const Channel& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return nlohmann::json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string status_json(int level, const std::string& message) {
  return nlohmann::json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

std::vector<std::uint8_t> message_data(std::uint32_t subscription_id, std::uint64_t receive_time_ns,
                                       const std::uint8_t* payload, std::size_t payload_bytes) {
  std::vector<std::uint8_t> out;
  out.reserve(1 + 4 + 8 + payload_bytes);
  out.push_back(0x01);
  for (std::size_t i = 0; i < 4; ++i)
    out.push_back(static_cast<std::uint8_t>(subscription_id >> (8 * i)));
  for (std::size_t i = 0; i < 8; ++i)
    out.push_back(static_cast<std::uint8_t>(receive_time_ns >> (8 * i)));
  out.insert(out.end(), payload, payload + payload_bytes);
  return out;
}

namespace {

// The uint32 field `key` of `j` into `out`; false when it is missing or not a whole uint32.
bool read_id(const nlohmann::json& j, const char* key, std::uint32_t& out) {
  if (!j.is_object() || !j.contains(key)) return false;
  const nlohmann::json& v = j[key];
  if (!v.is_number_integer() && !v.is_number_unsigned()) return false;
  const auto n = v.get<std::int64_t>();
  if (n < 0 || n > 0xFFFFFFFFLL) return false;
  out = static_cast<std::uint32_t>(n);
  return true;
}

}  // namespace

std::vector<std::string> Subscriptions::on_text(const std::string& text,
                                                const std::map<std::uint32_t, Channel>& channels) {
  const nlohmann::json message = nlohmann::json::parse(text, nullptr, false);
  if (message.is_discarded() || !message.is_object() || !message.contains("op") ||
      !message["op"].is_string())
    return {status_json(2, "not a JSON object with an op")};
  const std::string op = message["op"].get<std::string>();
  std::vector<std::string> replies;
  if (op == "subscribe") {
    const auto& list = message.value("subscriptions", nlohmann::json::array());
    if (!list.is_array()) return {status_json(2, "subscribe: subscriptions is not an array")};
    for (const auto& s : list) {
      std::uint32_t id = 0, channel = 0;
      if (!read_id(s, "id", id) || !read_id(s, "channelId", channel)) {
        replies.push_back(
            status_json(2, "subscribe: each subscription needs an id and a channelId"));
      } else if (channels.count(channel) == 0) {
        replies.push_back(status_json(2, "subscribe: no channel " + std::to_string(channel)));
      } else if (channel_of_.count(id) != 0) {
        replies.push_back(
            status_json(2, "subscribe: subscription id " + std::to_string(id) + " is in use"));
      } else {
        channel_of_[id] = channel;
      }
    }
    return replies;
  }
  if (op == "unsubscribe") {
    const auto& list = message.value("subscriptionIds", nlohmann::json::array());
    if (!list.is_array()) return {status_json(2, "unsubscribe: subscriptionIds is not an array")};
    for (const auto& j : list) {
      const nlohmann::json wrapped{{"id", j}};
      std::uint32_t id = 0;
      if (!read_id(wrapped, "id", id) || channel_of_.erase(id) == 0)
        replies.push_back(status_json(1, "unsubscribe: no subscription " + j.dump()));
    }
    return replies;
  }
  return {status_json(2, "op '" + op + "' is not supported by this server")};
}

std::vector<std::uint32_t> Subscriptions::on_channel(std::uint32_t channel_id) const {
  std::vector<std::uint32_t> out;
  for (const auto& [id, channel] : channel_of_)
    if (channel == channel_id) out.push_back(id);
  return out;
}

}  // namespace datethin::bridge
