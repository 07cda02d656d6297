#pragma once
// The bridge's DDS wiring: a reader per contract topic, each sample's bytes to the WebSocket
// server's subscribers as they arrive, and once a second the messages dropped for slow clients as
// the service's drops.

#include "bridge_server.hpp"

#include "datethin/dds/node.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/runtime/config.hpp"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace datethin::bridge {

[[nodiscard]] runtime::ConfigSchema config_schema();
[[nodiscard]] ServerOptions server_options(const runtime::Config& config);

class BridgeNode {
 public:
  // Listens as `options` say (throws std::runtime_error when it cannot).
  BridgeNode(dds::ServiceNode& node, const ServerOptions& options);

 private:
  dds::ServiceNode& node_;
  std::vector<std::unique_ptr<dds::RawReader>> readers_;
  std::map<std::string, std::uint64_t> dropped_;  // per topic, since the last report
  std::unique_ptr<Server> server_;
};

}  // namespace datethin::bridge
