#pragma once
// The command line every program shares: --config, --set, --domain, --instance, --log-level,
// --dds-config, --print-config. Programs add their own options and subcommands on the same
// CLI11 app, so `--help` lists everything.

#include "datethin/runtime/config.hpp"
#include "datethin/runtime/partition.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <exception>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace datethin::runtime {

struct RuntimeOptions {
  std::string service;   // program name, e.g. "sensor-fusion"
  std::string instance;  // defaults to the service name
  std::uint32_t domain_id = 0;
  std::string config_path;                    // empty: defaults only
  std::vector<std::string> config_overrides;  // --set KEY=VALUE, applied over the file
  std::string log_level = "info";
  std::string dds_config;  // empty: CYCLONEDDS_URI, else the project's loopback config
  bool print_config = false;
  Partition partition;  // 1/1: every task (only stages that scale out take --partition)
};

// What every program's command line has before its own options: --version (the project's
// version, from CMake) and --help that shows each option's default. Call it first: the defaults
// are captured for the options added after it.
void add_program_info(CLI::App& app);

// The project's version, "0.1.0" (CMake's project version).
[[nodiscard]] std::string_view project_version();

// Adds the shared options to `app`. `schema` is the service's config schema (for --print-config).
void add_runtime_options(CLI::App& app, RuntimeOptions& options);

// Adds --partition K/N (scale-out by task id) for the stages that share work between instances.
void add_partition_option(CLI::App& app, RuntimeOptions& options);

// Exit codes shared by every program.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;  // bad command line or config

// The end of a program on an exception: "program: what" on `err`, and kExitUsage for a
// std::invalid_argument (a bad argument), else kExitFailure.
int exit_on_exception(std::string_view program, const std::exception& e, std::ostream& err);

}  // namespace datethin::runtime
