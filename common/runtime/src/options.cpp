#include "datethin/runtime/options.hpp"

#include <stdexcept>

namespace datethin::runtime {

std::string_view project_version() {
  return DATETHIN_VERSION;
}

void add_program_info(CLI::App& app) {
  app.set_version_flag("--version", "datethin " + std::string(project_version()));
  app.option_defaults()->always_capture_default();
}

void add_runtime_options(CLI::App& app, RuntimeOptions& options) {
  app.add_option("--config", options.config_path, "JSON config file (validated at start-up)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", options.config_overrides,
                 "KEY=VALUE: one config key over the file's (repeatable)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--domain", options.domain_id, "DDS domain id")->check(CLI::Range(0, 230));
  app.add_option("--instance", options.instance, "instance name (default: the service name)");
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_option("--dds-config", options.dds_config,
                 "Cyclone DDS config file (default: $CYCLONEDDS_URI, else the loopback config)")
      ->check(CLI::ExistingFile);
  app.add_flag("--print-config", options.print_config,
               "print the config keys and defaults, then exit");
}

void add_partition_option(CLI::App& app, RuntimeOptions& options) {
  app.add_option_function<std::string>(
         "--partition",
         [&options](const std::string& text) { options.partition = Partition::parse(text); },
         "handle only the task ids of partition K of N (scale-out, docs/services.md); default 1/1: "
         "all")
      ->check([](const std::string& text) {
        try {
          Partition::parse(text);
          return std::string();
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
      });
}

int exit_on_exception(std::string_view program, const std::exception& e, std::ostream& err) {
  err << program << ": " << e.what() << "\n";
  return dynamic_cast<const std::invalid_argument*>(&e) != nullptr ? kExitUsage : kExitFailure;
}

}  // namespace datethin::runtime
