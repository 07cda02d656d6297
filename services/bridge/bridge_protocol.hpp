#pragma once
// The Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1, the public spec at
// github.com/foxglove/ws-protocol, docs/spec.md) as data: what the server sends, and one client's
// subscriptions from what it asks. No sockets and no DDS here. C++17, like bridge_server.cpp
// (websocketpp 0.8 does not compile as C++20).

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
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

// capabilities: "time", "clientPublish"; supported_encodings: what clients may publish in.
[[nodiscard]] std::string server_info_json(const std::string& name, const std::string& session_id,
                                           const std::vector<std::string>& capabilities,
                                           const std::vector<std::string>& supported_encodings);
[[nodiscard]] std::string advertise_json(const std::vector<Channel>& channels);
// level: 0 info, 1 warning, 2 error.
[[nodiscard]] std::string status_json(int level, const std::string& message);
// Binary Message Data: opcode 0x01, uint32 subscription id, uint64 receive time (ns), payload;
// little-endian.
[[nodiscard]] std::vector<std::uint8_t> message_data(std::uint32_t subscription_id,
                                                     std::uint64_t receive_time_ns,
                                                     const std::uint8_t* payload,
                                                     std::size_t payload_bytes);

// Binary Time: opcode 0x02, uint64 time (ns); little-endian.
[[nodiscard]] std::vector<std::uint8_t> time_message(std::uint64_t time_ns);

// A channel a client advertised to publish on.
struct ClientChannel {
  std::string topic;
  std::string encoding;  // "cdr" or "json"
};

// One binary Client Message Data frame: opcode 0x01, uint32 client channel id, payload.
struct ClientMessage {
  std::uint32_t channel_id = 0;
  std::vector<std::uint8_t> payload;
};
// Nullopt for a frame that is not one (too short, another opcode).
[[nodiscard]] std::optional<ClientMessage> parse_client_message(const std::string& frame);

// What one text message from a client asked for.
struct ClientRequest {
  std::vector<std::string> replies;                                 // status messages to send back
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subscribed;  // subscription, channel
};

// One client's session: what it subscribed to (subscription id -> channel id) and the channels it
// advertised to publish on.
class ClientSession {
 public:
  // Applies one text message against the channels advertised to it and the topics it may publish
  // on (empty: none, the server has no clientPublish). An unknown op, bad JSON, an unknown channel,
  // a reused id or a topic it may not publish on is answered with an error status, never an
  // exception.
  ClientRequest on_text(const std::string& text, const std::map<std::uint32_t, Channel>& channels,
                        const std::set<std::string>& publishable);
  // The subscription ids on `channel_id`: at most one per client by the spec, kept as a list.
  [[nodiscard]] std::vector<std::uint32_t> on_channel(std::uint32_t channel_id) const;
  [[nodiscard]] std::size_t size() const { return channel_of_.size(); }
  // The channel the client advertised as `id`; nullptr when it did not (or unadvertised it).
  [[nodiscard]] const ClientChannel* client_channel(std::uint32_t id) const;

 private:
  std::map<std::uint32_t, std::uint32_t> channel_of_;
  std::map<std::uint32_t, ClientChannel> published_;
};

}  // namespace datethin::bridge
