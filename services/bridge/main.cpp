// datethin-bridge: the stack live in Foxglove. A Foxglove WebSocket server (foxglove.websocket.v1)
// advertising every contract topic as CDR with its IDL schema; bound to 127.0.0.1 unless
// --bind says otherwise; the live page over HTTP on the same port. Read-only unless
// --allow-publish lets clients publish SafetyStop and TaskCancel.
#include "bridge_node.hpp"

#include "datethin/dds/service_main.hpp"

#include <optional>
#include <string>

using namespace datethin;

int main(int argc, char** argv) {
  std::optional<std::string> bind;
  std::optional<int> port;
  bool allow_publish = false;
  return dds::service_main(
      argc, argv,
      {
          .name = "bridge",
          .description = "Foxglove WebSocket bridge: every contract topic live, for Foxglove "
                         "the live page (http://127.0.0.1:8765/ by default)",
          .schema = bridge::config_schema(),
          .add_options =
              [&](CLI::App& app) {
                app.add_option("--bind", bind, "listen address (overrides bind_address)");
                app.add_option("--port", port, "TCP port (overrides port; 0: any free one)")
                    ->check(CLI::Range(0, 65535));
                app.add_flag("--allow-publish", allow_publish,
                             "let clients publish SafetyStop and TaskCancel (overrides "
                             "allow_publish)");
              },
          .offline = {},
          .partitioned = false,
          .run =
              [&](dds::ServiceNode& node, const runtime::Config& config) {
                bridge::ServerOptions options = bridge::server_options(config);
                if (bind) options.bind_address = *bind;
                if (port) options.port = static_cast<std::uint16_t>(*port);
                if (allow_publish) options.publishable_topics = bridge::publishable_topics();
                bridge::yield_cpu(config, node.log());
                bridge::BridgeNode bridge(node, options);
                return node.run();
              },
      });
}
