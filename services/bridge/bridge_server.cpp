#include "bridge_server.hpp"

#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <algorithm>
#include <chrono>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace datethin::bridge {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using websocketpp::connection_hdl;

struct Server::Impl {
  ServerOptions options;
  std::map<std::uint32_t, Channel> channels;
  std::string advertise;
  WsServer ws;
  mutable std::mutex mutex;
  std::map<connection_hdl, Subscriptions, std::owner_less<connection_hdl>> clients;
  std::thread io;

  void send_text(connection_hdl hdl, const std::string& text) {
    std::error_code ec;
    ws.send(hdl, text, websocketpp::frame::opcode::text, ec);
  }

  bool on_validate(connection_hdl hdl) {
    const auto con = ws.get_con_from_hdl(hdl);
    const auto& wanted = con->get_requested_subprotocols();
    if (std::find(wanted.begin(), wanted.end(), kSubprotocol) == wanted.end()) {
      con->set_status(websocketpp::http::status_code::bad_request);
      return false;
    }
    con->select_subprotocol(kSubprotocol);
    return true;
  }

  void on_open(connection_hdl hdl) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      clients.emplace(hdl, Subscriptions{});
    }
    const auto session = std::to_string(std::chrono::system_clock::now().time_since_epoch() /
                                        std::chrono::milliseconds(1));
    send_text(hdl, server_info_json(options.name, session));
    send_text(hdl, advertise);
  }

  void on_close(connection_hdl hdl) {
    std::lock_guard<std::mutex> lock(mutex);
    clients.erase(hdl);
  }

  void on_message(connection_hdl hdl, const WsServer::message_ptr& message) {
    if (message->get_opcode() != websocketpp::frame::opcode::text) {
      send_text(hdl, status_json(2, "binary client messages are not accepted (no clientPublish)"));
      return;
    }
    std::vector<std::string> replies;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto client = clients.find(hdl);
      if (client == clients.end()) return;
      replies = client->second.on_text(message->get_payload(), channels);
    }
    for (const auto& r : replies) send_text(hdl, r);
  }
};

Server::Server(ServerOptions options, std::vector<Channel> channels)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  s.advertise = advertise_json(channels);
  for (auto& c : channels) s.channels.emplace(c.id, std::move(c));
  s.ws.clear_access_channels(websocketpp::log::alevel::all);
  s.ws.clear_error_channels(websocketpp::log::elevel::all);
  s.ws.init_asio();
  s.ws.set_reuse_addr(true);
  s.ws.set_validate_handler([&s](connection_hdl h) { return s.on_validate(h); });
  s.ws.set_open_handler([&s](connection_hdl h) { s.on_open(h); });
  s.ws.set_close_handler([&s](connection_hdl h) { s.on_close(h); });
  s.ws.set_fail_handler([&s](connection_hdl h) { s.on_close(h); });
  s.ws.set_message_handler(
      [&s](connection_hdl h, const WsServer::message_ptr& m) { s.on_message(h, m); });
  std::error_code ec;
  const auto address = asio::ip::make_address(s.options.bind_address, ec);
  if (!ec) s.ws.listen(asio::ip::tcp::endpoint(address, s.options.port), ec);
  if (!ec) s.ws.start_accept(ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + s.options.bind_address + ":" +
                             std::to_string(s.options.port) + ": " + ec.message());
  }
  s.io = std::thread([&s] {
    for (;;) {
      try {
        s.ws.run();
        return;
      } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): a bad peer; keep serving
      }
    }
  });
}

Server::~Server() {
  Impl& s = *impl_;
  std::error_code ec;
  s.ws.stop_listening(ec);
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    for (const auto& [hdl, subs] : s.clients)
      s.ws.close(hdl, websocketpp::close::status::going_away, "server stopping", ec);
  }
  s.ws.stop();
  if (s.io.joinable()) s.io.join();
}

std::uint16_t Server::port() const {
  std::error_code ec;
  const auto endpoint = impl_->ws.get_local_endpoint(ec);
  return ec ? 0 : endpoint.port();
}

std::size_t Server::clients() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->clients.size();
}

std::size_t Server::publish(std::uint32_t channel_id, std::uint64_t receive_time_ns,
                            const std::vector<std::uint8_t>& payload) {
  Impl& s = *impl_;
  std::size_t dropped = 0;
  std::lock_guard<std::mutex> lock(s.mutex);
  for (const auto& [hdl, subs] : s.clients) {
    for (const std::uint32_t id : subs.on_channel(channel_id)) {
      std::error_code ec;
      const auto con = s.ws.get_con_from_hdl(hdl, ec);
      if (ec) continue;
      if (con->get_buffered_amount() + payload.size() > s.options.max_queued_bytes) {
        ++dropped;
        continue;
      }
      const auto bytes = message_data(id, receive_time_ns, payload.data(), payload.size());
      con->send(bytes.data(), bytes.size(), websocketpp::frame::opcode::binary);
    }
  }
  return dropped;
}

}  // namespace datethin::bridge
