#pragma once
// The Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1, the public spec at
// github.com/foxglove/ws-protocol, docs/spec.md) as data: what the server sends, and one client's
// subscriptions from what it asks. No sockets and no DDS here. C++17, like bridge_server.cpp
// (websocketpp 0.8 does not compile as C++20).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace datethin::bridge {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

// One advertised channel: a contract topic, its messages as the CDR bytes DDS carries.
struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         // "cdr"
  std::string schema_name;      // "datethin::CameraFrame"
  std::string schema;           // the IDL text
  std::string schema_encoding;  // "omgidl"
};

[[nodiscard]] std::string server_info_json(const std::string& name, const std::string& session_id);
[[nodiscard]] std::string advertise_json(const std::vector<Channel>& channels);
// level: 0 info, 1 warning, 2 error.
[[nodiscard]] std::string status_json(int level, const std::string& message);
// Binary Message Data: opcode 0x01, uint32 subscription id, uint64 receive time (ns), payload;
// little-endian.
[[nodiscard]] std::vector<std::uint8_t> message_data(std::uint32_t subscription_id,
                                                     std::uint64_t receive_time_ns,
                                                     const std::uint8_t* payload,
                                                     std::size_t payload_bytes);

// What one client subscribed to: subscription id -> channel id.
class Subscriptions {
 public:
  // Applies one text message from the client against the channels advertised to it; returns the
  // status messages to send back (an unknown op, bad JSON, an unknown channel or a reused
  // subscription id is answered with an error status, never an exception).
  std::vector<std::string> on_text(const std::string& text,
                                   const std::map<std::uint32_t, Channel>& channels);
  // The subscription ids on `channel_id`: at most one per client by the spec, kept as a list.
  [[nodiscard]] std::vector<std::uint32_t> on_channel(std::uint32_t channel_id) const;
  [[nodiscard]] std::size_t size() const { return channel_of_.size(); }

 private:
  std::map<std::uint32_t, std::uint32_t> channel_of_;
};

}  // namespace datethin::bridge
