#pragma once
// A Foxglove WebSocket server (bridge_protocol.hpp) on websocketpp with standalone asio, its I/O on
// a thread of its own. Every client gets serverInfo and the advertised channels on connecting and
// a bounded send queue: a message for a client whose queue is full is dropped and counted, so a
// slow client never slows the caller. Plain HTTP requests on the same port get the pages it was
// given. No DDS here; C++17 (websocketpp 0.8 is not C++20).

#include "bridge_protocol.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace datethin::bridge {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8765;  // 0: any free port (port() says which)
  std::string name = "datethin-bridge";
  std::size_t max_queued_bytes = 16U << 20U;  // per client
  std::set<std::string> publishable_topics;   // empty: clients cannot publish
};

// A file served over HTTP at its path ("/", "/live.js").
struct Page {
  std::string content_type;
  std::string body;
};

// A message sent to one client alone: what a channel's late subscriber gets at once.
struct Replay {
  std::uint64_t receive_time_ns = 0;
  std::vector<std::uint8_t> payload;
};

// What the server asks its owner, from the I/O thread.
struct ServerHooks {
  // A client subscribed to `channel_id`: the messages it gets at once (the channel's state).
  std::function<std::vector<Replay>(std::uint32_t channel_id)> on_subscribe;
  // A client published on one of publishable_topics: an error to answer with, or empty.
  std::function<std::string(const ClientChannel& channel, const std::vector<std::uint8_t>& payload)>
      on_client_message;
};

class Server {
 public:
  // Listens at once; throws std::runtime_error naming the address when it cannot.
  Server(ServerOptions options, std::vector<Channel> channels, std::map<std::string, Page> pages,
         ServerHooks hooks);
  ~Server();  // closes every connection and joins the I/O thread
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  [[nodiscard]] std::uint16_t port() const;
  [[nodiscard]] std::size_t clients() const;
  // From any thread: the message to every client subscribed to `channel_id`. Returns how many
  // clients' queues were full (the message was dropped for them).
  std::size_t publish(std::uint32_t channel_id, std::uint64_t receive_time_ns,
                      const std::vector<std::uint8_t>& payload);
  // Whether any client is subscribed to `channel_id` (work for nobody can be skipped).
  [[nodiscard]] bool subscribed(std::uint32_t channel_id) const;
  // Channels that appear at run time (a new camera, a new arm), advertised to every client.
  void add_channels(const std::vector<Channel>& channels);
  // From any thread: the server's time to every client told of the `time` capability. The
  // capability is offered to clients that connect after the first call.
  void publish_time(std::uint64_t time_ns);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace datethin::bridge
