#include "bridge_server.hpp"

#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace datethin::bridge {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using websocketpp::connection_hdl;

namespace {
struct Client {
  ClientSession session;
  bool told_time = false;  // its serverInfo offered the time capability
};
}  // namespace

struct Server::Impl {
  ServerOptions options;
  std::map<std::string, Page> pages;
  ServerHooks hooks;
  WsServer ws;
  mutable std::mutex mutex;  // guards channels and clients
  std::map<std::uint32_t, Channel> channels;
  std::map<connection_hdl, Client, std::owner_less<connection_hdl>> clients;
  std::atomic<bool> has_time{false};
  std::thread io;

  void send_text(connection_hdl hdl, const std::string& text) {
    std::error_code ec;
    ws.send(hdl, text, websocketpp::frame::opcode::text, ec);
  }

  // Binary bytes to one client unless its queue is full; false when they were dropped.
  bool send_bounded(connection_hdl hdl, const std::vector<std::uint8_t>& bytes) {
    std::error_code ec;
    const auto con = ws.get_con_from_hdl(hdl, ec);
    if (ec) return true;  // gone: nothing to count
    if (con->get_buffered_amount() + bytes.size() > options.max_queued_bytes) return false;
    con->send(bytes.data(), bytes.size(), websocketpp::frame::opcode::binary);
    return true;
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

  void on_http(connection_hdl hdl) {
    const auto con = ws.get_con_from_hdl(hdl);
    std::string path = con->get_resource();
    path = path.substr(0, path.find('?'));
    const auto page = pages.find(path);
    if (page == pages.end()) {
      con->set_status(websocketpp::http::status_code::not_found);
      con->append_header("Content-Type", "text/plain; charset=utf-8");
      con->set_body("not found: " + path + "\n");
      return;
    }
    con->set_status(websocketpp::http::status_code::ok);
    con->append_header("Content-Type", page->second.content_type);
    con->append_header("Cache-Control", "no-store");
    con->set_body(page->second.body);
  }

  void on_open(connection_hdl hdl) {
    std::vector<std::string> capabilities;
    const bool time = has_time.load();
    if (time) capabilities.emplace_back("time");
    std::vector<std::string> encodings;
    if (!options.publishable_topics.empty()) {
      capabilities.emplace_back("clientPublish");
      encodings = {"cdr", "json"};
    }
    const auto session = std::to_string(std::chrono::system_clock::now().time_since_epoch() /
                                        std::chrono::milliseconds(1));
    std::string advertise;
    {
      std::lock_guard<std::mutex> lock(mutex);
      clients.emplace(hdl, Client{ClientSession{}, time});
      std::vector<Channel> list;
      for (const auto& [id, c] : channels) list.push_back(c);
      advertise = advertise_json(list);
    }
    send_text(hdl, server_info_json(options.name, session, capabilities, encodings));
    send_text(hdl, advertise);
  }

  void on_close(connection_hdl hdl) {
    std::lock_guard<std::mutex> lock(mutex);
    clients.erase(hdl);
  }

  void on_binary(connection_hdl hdl, const std::string& frame) {
    const auto message = parse_client_message(frame);
    if (options.publishable_topics.empty() || !message) {
      send_text(hdl, status_json(2, options.publishable_topics.empty()
                                        ? "clients cannot publish here (no --allow-publish)"
                                        : "a binary message that is not Client Message Data"));
      return;
    }
    ClientChannel channel;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto client = clients.find(hdl);
      if (client == clients.end()) return;
      const ClientChannel* c = client->second.session.client_channel(message->channel_id);
      if (c == nullptr) {
        send_text(hdl, status_json(2, "no client channel " + std::to_string(message->channel_id) +
                                          " (advertise it first)"));
        return;
      }
      channel = *c;
    }
    if (const std::string error = hooks.on_client_message(channel, message->payload);
        !error.empty())
      send_text(hdl, status_json(2, channel.topic + ": " + error));
  }

  void on_message(connection_hdl hdl, const WsServer::message_ptr& message) {
    if (message->get_opcode() != websocketpp::frame::opcode::text) {
      on_binary(hdl, message->get_payload());
      return;
    }
    ClientRequest request;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto client = clients.find(hdl);
      if (client == clients.end()) return;
      request = client->second.session.on_text(message->get_payload(), channels,
                                               options.publishable_topics);
    }
    for (const auto& r : request.replies) send_text(hdl, r);
    for (const auto& [subscription, channel] : request.subscribed) {
      if (!hooks.on_subscribe) break;
      for (const Replay& r : hooks.on_subscribe(channel))
        send_bounded(
            hdl, message_data(subscription, r.receive_time_ns, r.payload.data(), r.payload.size()));
    }
  }
};

Server::Server(ServerOptions options, std::vector<Channel> channels,
               std::map<std::string, Page> pages, ServerHooks hooks)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  s.pages = std::move(pages);
  s.hooks = std::move(hooks);
  for (auto& c : channels) s.channels.emplace(c.id, std::move(c));
  s.ws.clear_access_channels(websocketpp::log::alevel::all);
  s.ws.clear_error_channels(websocketpp::log::elevel::all);
  s.ws.init_asio();
  s.ws.set_reuse_addr(true);
  s.ws.set_validate_handler([&s](connection_hdl h) { return s.on_validate(h); });
  s.ws.set_http_handler([&s](connection_hdl h) { s.on_http(h); });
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
    for (const auto& [hdl, client] : s.clients)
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
  for (const auto& [hdl, client] : s.clients) {
    for (const std::uint32_t id : client.session.on_channel(channel_id)) {
      if (!s.send_bounded(hdl, message_data(id, receive_time_ns, payload.data(), payload.size())))
        ++dropped;
    }
  }
  return dropped;
}

bool Server::subscribed(std::uint32_t channel_id) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return std::any_of(impl_->clients.begin(), impl_->clients.end(), [&](const auto& c) {
    return !c.second.session.on_channel(channel_id).empty();
  });
}

void Server::add_channels(const std::vector<Channel>& channels) {
  Impl& s = *impl_;
  const std::string advertise = advertise_json(channels);
  std::lock_guard<std::mutex> lock(s.mutex);
  for (const Channel& c : channels) s.channels[c.id] = c;
  for (const auto& [hdl, client] : s.clients) s.send_text(hdl, advertise);
}

void Server::publish_time(std::uint64_t time_ns) {
  Impl& s = *impl_;
  s.has_time = true;
  const auto bytes = time_message(time_ns);
  std::lock_guard<std::mutex> lock(s.mutex);
  for (const auto& [hdl, client] : s.clients)
    if (client.told_time) s.send_bounded(hdl, bytes);
}

}  // namespace datethin::bridge
