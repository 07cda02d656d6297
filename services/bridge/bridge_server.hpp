#pragma once
// A Foxglove WebSocket server (bridge_protocol.hpp) on websocketpp with standalone asio, its I/O on
// a thread of its own. Every client gets serverInfo and the advertised channels on connecting and
// a bounded send queue: a message for a client whose queue is full is dropped and counted, so a
// slow client never slows the caller. No DDS here; C++17 (websocketpp 0.8 is not C++20).

#include "bridge_protocol.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace datethin::bridge {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8765;  // 0: any free port (port() says which)
  std::string name = "datethin-bridge";
  std::size_t max_queued_bytes = 16U << 20U;  // per client
};

class Server {
 public:
  // Listens at once; throws std::runtime_error naming the address when it cannot.
  Server(ServerOptions options, std::vector<Channel> channels);
  ~Server();  // closes every connection and joins the I/O thread
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  [[nodiscard]] std::uint16_t port() const;
  [[nodiscard]] std::size_t clients() const;
  // From any thread: the message to every client subscribed to `channel_id`. Returns how many
  // clients' queues were full (the message was dropped for them).
  std::size_t publish(std::uint32_t channel_id, std::uint64_t receive_time_ns,
                      const std::vector<std::uint8_t>& payload);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace datethin::bridge
