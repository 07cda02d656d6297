#include "datethin/dds/service_main.hpp"

#include "datethin/runtime/log.hpp"
#include "datethin/runtime/memory.hpp"

#include <iostream>

namespace datethin::dds {

int service_main(int argc, char** argv, ServiceDefinition def) {
  // First, before any thread exists, so every thread inherits the blocked signals.
  Shutdown::install();
  // Camera frames are megabytes: reuse freed pages instead of faulting in new ones per frame.
  (void)runtime::reuse_freed_memory_for_large_buffers();

  runtime::RuntimeOptions options;
  options.service = def.name;
  CLI::App app{def.description, def.name};
  runtime::add_program_info(app);
  // A repeated option takes its last value (CLI11's default refuses it), so arguments appended
  // after a compose file's command (`datethin-launch --extra "bunch-generator=--count 20"`)
  // override the file's. Options that collect several values keep all of them.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  runtime::add_runtime_options(app, options);
  if (def.partitioned) runtime::add_partition_option(app, options);
  app.fallthrough();  // shared options may also follow a subcommand
  if (def.add_options) def.add_options(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? runtime::kExitOk : runtime::kExitUsage;
  }
  if (options.print_config) {
    std::cout << def.schema.describe();
    return runtime::kExitOk;
  }
  if (options.instance.empty()) options.instance = def.name;

  runtime::Config config;
  try {
    config = def.schema.load(options.config_path, options.config_overrides);
  } catch (const runtime::ConfigError& e) {
    std::cerr << def.name << ": " << e.what() << "\n";
    return runtime::kExitUsage;
  }

  std::shared_ptr<spdlog::logger> log;
  try {
    log = runtime::init_logging(options.service, options.instance, options.log_level);
  } catch (const std::exception& e) {
    std::cerr << def.name << ": " << e.what() << "\n";
    return runtime::kExitUsage;
  }

  try {
    const std::string dds_config = apply_dds_config(options.dds_config);
    if (def.offline) {
      if (const auto code = def.offline(options, config)) return *code;
    }
    log->info("\"starting\" domain={} dds_config={} config={} partition={}", options.domain_id,
              runtime::quoted(dds_config),
              runtime::quoted(options.config_path.empty() ? "(defaults)" : options.config_path),
              options.partition.to_string());
    ServiceNode node(ServiceNode::Settings{options, def.owns_clock && def.owns_clock(),
                                           std::chrono::milliseconds(1000)});
    return def.run(node, config);
  } catch (const runtime::ConfigError& e) {
    log->error("{}", runtime::quoted(e.what()));
    return runtime::kExitUsage;
  } catch (const std::exception& e) {
    log->critical("\"failed\" reason={}", runtime::quoted(e.what()));
    return runtime::kExitFailure;
  }
}

}  // namespace datethin::dds
