#pragma once
// What every program's main() does, once: signals, command line, config, logs, DDS config,
// node, run; with the project's exit codes (0 ok, 1 failure, 2 bad command line or config).
//
//   int main(int argc, char** argv) {
//     return datethin::dds::service_main(argc, argv, {
//         .name = "sensor-fusion", .description = "...", .schema = fusion_config_schema(),
//         .run = [](datethin::dds::ServiceNode& node, const datethin::runtime::Config& config) {
//           FusionNode fusion(node, config);
//           return node.run();
//         }});
//   }

#include "datethin/dds/node.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>

namespace datethin::dds {

struct ServiceDefinition {
  std::string name;
  std::string description;
  runtime::ConfigSchema schema;
  // Adds program-specific options or subcommands (optional).
  std::function<void(CLI::App&)> add_options;
  // Runs instead of the service when it returns a value (e.g. an offline subcommand was chosen).
  // The DDS config is already applied, so it may create its own participant in options.domain_id.
  std::function<std::optional<int>(const runtime::RuntimeOptions&, const runtime::Config&)> offline;
  // Whether instances of this stage share work by task id (--partition K/N, ServiceNode::owns).
  bool partitioned = false;
  // Builds the service on the node and runs it; returns the exit code.
  std::function<int(ServiceNode&, const runtime::Config&)> run;
  // Whether this program publishes SimClock instead of following it; asked after the command line
  // is parsed, so an option may decide it (arm-sim's --rate-factor). Empty: follows the clock.
  std::function<bool()> owns_clock{};
};

int service_main(int argc, char** argv, ServiceDefinition definition);

}  // namespace datethin::dds
