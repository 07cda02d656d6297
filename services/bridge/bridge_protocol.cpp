#include "bridge_protocol.hpp"

#include <nlohmann/json.hpp>

namespace datethin::bridge {

std::string server_info_json(const std::string& name, const std::string& session_id,
                             const std::vector<std::string>& capabilities,
                             const std::vector<std::string>& supported_encodings) {
  nlohmann::json info{{"op", "serverInfo"},
                      {"name", name},
                      {"capabilities", capabilities},
                      {"metadata", nlohmann::json::object()},
                      {"sessionId", session_id}};
  if (!supported_encodings.empty()) info["supportedEncodings"] = supported_encodings;
  return info.dump();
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

std::vector<std::uint8_t> time_message(std::uint64_t time_ns) {
  std::vector<std::uint8_t> out{0x02};
  for (std::size_t i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(time_ns >> (8 * i)));
  return out;
}

std::optional<ClientMessage> parse_client_message(const std::string& frame) {
  if (frame.size() < 5 || static_cast<std::uint8_t>(frame[0]) != 0x01) return std::nullopt;
  ClientMessage m;
  for (std::size_t i = 0; i < 4; ++i)
    m.channel_id |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(frame[1 + i])) << (8 * i);
  m.payload.assign(frame.begin() + 5, frame.end());
  return m;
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

namespace {

using Json = nlohmann::json;

// The op's list field `key`: an array, or nullopt (answered with `op: key is not an array`).
std::optional<Json> list_of(const Json& message, const char* key) {
  const Json list = message.value(key, Json::array());
  if (!list.is_array()) return std::nullopt;
  return list;
}

}  // namespace

ClientRequest ClientSession::on_text(const std::string& text,
                                     const std::map<std::uint32_t, Channel>& channels,
                                     const std::set<std::string>& publishable) {
  const Json message = Json::parse(text, nullptr, false);
  if (message.is_discarded() || !message.is_object() || !message.contains("op") ||
      !message["op"].is_string())
    return {{status_json(2, "not a JSON object with an op")}, {}};
  const std::string op = message["op"].get<std::string>();
  const char* list_key = op == "subscribe"     ? "subscriptions"
                         : op == "unsubscribe" ? "subscriptionIds"
                         : op == "advertise"   ? "channels"
                                               : "channelIds";
  const bool known = op == "subscribe" || op == "unsubscribe" ||
                     (!publishable.empty() && (op == "advertise" || op == "unadvertise"));
  if (!known) return {{status_json(2, "op '" + op + "' is not supported by this server")}, {}};
  const auto list = list_of(message, list_key);
  if (!list) return {{status_json(2, op + ": " + list_key + " is not an array")}, {}};
  ClientRequest out;
  for (const Json& item : *list) {
    std::uint32_t id = 0, channel = 0;
    const Json wrapped{{"id", item}};
    if (op == "subscribe") {
      if (!read_id(item, "id", id) || !read_id(item, "channelId", channel)) {
        out.replies.push_back(
            status_json(2, "subscribe: each subscription needs an id and a channelId"));
      } else if (channels.count(channel) == 0) {
        out.replies.push_back(status_json(2, "subscribe: no channel " + std::to_string(channel)));
      } else if (channel_of_.count(id) != 0) {
        out.replies.push_back(
            status_json(2, "subscribe: subscription id " + std::to_string(id) + " is in use"));
      } else {
        channel_of_[id] = channel;
        out.subscribed.emplace_back(id, channel);
      }
    } else if (op == "unsubscribe") {
      if (!read_id(wrapped, "id", id) || channel_of_.erase(id) == 0)
        out.replies.push_back(status_json(1, "unsubscribe: no subscription " + item.dump()));
    } else if (op == "advertise") {
      const std::string topic = item.is_object() ? item.value("topic", "") : "";
      const std::string encoding = item.is_object() ? item.value("encoding", "") : "";
      if (!read_id(item, "id", id)) {
        out.replies.push_back(status_json(2, "advertise: each channel needs an id"));
      } else if (publishable.count(topic) == 0) {
        std::string allowed;
        for (const auto& t : publishable) allowed += (allowed.empty() ? "" : ", ") + t;
        out.replies.push_back(status_json(
            2, "advertise: publishing on '" + topic + "' is not allowed (only " + allowed + ")"));
      } else if (encoding != "cdr" && encoding != "json") {
        out.replies.push_back(
            status_json(2, "advertise: encoding '" + encoding + "' is not supported (cdr, json)"));
      } else {
        published_[id] = {topic, encoding};
      }
    } else if (!read_id(wrapped, "id", id) || published_.erase(id) == 0) {
      out.replies.push_back(status_json(1, "unadvertise: no channel " + item.dump()));
    }
  }
  return out;
}

const ClientChannel* ClientSession::client_channel(std::uint32_t id) const {
  const auto c = published_.find(id);
  return c == published_.end() ? nullptr : &c->second;
}

std::vector<std::uint32_t> ClientSession::on_channel(std::uint32_t channel_id) const {
  std::vector<std::uint32_t> out;
  for (const auto& [id, channel] : channel_of_)
    if (channel == channel_id) out.push_back(id);
  return out;
}

}  // namespace datethin::bridge
