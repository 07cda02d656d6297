#include "bridge_node.hpp"

#include "datethin/dds/registry.hpp"
#include "datethin/idl_text.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/runtime/log.hpp"

namespace datethin::bridge {

runtime::ConfigSchema config_schema() {
  runtime::ConfigSchema s;
  s.string("bind_address", "127.0.0.1",
           "address the WebSocket server listens on (loopback unless set otherwise)");
  s.integer("port", 8765, "TCP port of the WebSocket server (0: any free port)", 0, 65535);
  s.number("max_client_queue_mib", 16.0,
           "bytes waiting to be sent to one client; beyond it its messages are dropped, counted",
           0.1, 4096.0);
  return s;
}

namespace {

// Every contract topic as a channel: the CDR bytes DDS carries, with the IDL as its schema.
std::vector<Channel> contract_channels() {
  std::vector<Channel> out;
  for (const dds::TopicTypeInfo& type : dds::topic_types()) {
    out.push_back({.id = static_cast<std::uint32_t>(out.size() + 1),
                   .topic = std::string(type.name),
                   .encoding = "cdr",
                   .schema_name = type.descriptor->m_typename,
                   .schema = std::string(kIdlText),
                   .schema_encoding = "omgidl"});
  }
  return out;
}

}  // namespace

ServerOptions server_options(const runtime::Config& config) {
  ServerOptions options;
  options.bind_address = config.string("bind_address");
  options.port = static_cast<std::uint16_t>(config.integer("port"));
  options.max_queued_bytes =
      static_cast<std::size_t>(config.number("max_client_queue_mib") * 1024.0 * 1024.0);
  return options;
}

BridgeNode::BridgeNode(dds::ServiceNode& node, const ServerOptions& options) : node_(node) {
  const std::vector<Channel> channels = contract_channels();
  server_ = std::make_unique<Server>(options, channels);
  for (const Channel& channel : channels) {
    const auto* type = dds::find_topic_type(channel.topic);
    readers_.push_back(std::make_unique<dds::RawReader>(node.participant(), *type));
    auto* reader = readers_.back().get();
    node.watch(
        reader->handle(),
        [this, reader, id = channel.id, topic = channel.topic] {
          for (;;) {
            const auto samples = reader->take(32);
            if (samples.empty()) return;
            for (const auto& s : samples) {
              const auto now = static_cast<std::uint64_t>(runtime::wall_now_ns());
              if (const auto n = server_->publish(id, now, s.bytes)) dropped_[topic] += n;
            }
          }
        },
        [] {});
  }
  node.every(std::chrono::seconds(1), [this] {
    for (auto& [topic, n] : dropped_) {
      if (n == 0) continue;
      node_.drop(topic, n, "a client's send queue is full (a slow client; max_client_queue_mib)");
      node_.add_to_counter("client_queue_full." + topic, n);
      n = 0;
    }
    node_.set_counter("clients", server_->clients());
  });
  node.log().info("\"listening\" url=ws://{}:{} subprotocol={} channels={}", options.bind_address,
                  server_->port(), kSubprotocol, channels.size());
}

}  // namespace datethin::bridge
