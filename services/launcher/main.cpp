// datethin-launch: start the stack natively from deploy/docker-compose.yml.
#include "supervisor.hpp"

#include "datethin/runtime/options.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

using namespace datethin;

namespace {

struct LaunchOptions {
  std::string file = std::string(DATETHIN_SOURCE_DIR) + "/deploy/docker-compose.yml";
  std::vector<std::string> only, profiles, extra, scale;
  std::uint32_t domain = 0;
  std::string dds_config;
  std::string secure_dir;
  launcher::SupervisorOptions supervisor;
};

void add_options(CLI::App& app, LaunchOptions& o) {
  app.add_option("--file", o.file, "compose file with the service list")->check(CLI::ExistingFile);
  app.add_option("--only", o.only, "start only these services (comma separated)")->delimiter(',');
  app.add_option("--profile", o.profiles,
                 "also start the services of this compose profile (e.g. live: the bridge; "
                 "comma separated)")
      ->delimiter(',');
  app.add_option("--scale", o.scale,
                 "SERVICE=N: run N instances of a service that scales out (x-replica-args in the "
                 "compose file), "
                 "or N: every such service N times (repeatable; docs/services.md, Scale-out)");
  app.add_option("--extra", o.extra,
                 "SERVICE=ARGS: append arguments to a service's command; with --scale, NAME=ARGS "
                 "goes to every "
                 "instance and NAME-K=ARGS to instance K (repeatable)");
  app.add_option("--domain", o.domain, "DDS domain id passed to every service")
      ->check(CLI::Range(0, 230));
  app.add_option("--dds-config", o.dds_config,
                 "Cyclone DDS config for every service (default: loopback)")
      ->check(CLI::ExistingFile);
  app.add_option("--secure", o.secure_dir,
                 "DDS Security: each service its own identity from this folder (made by "
                 "deploy/security/make-security.sh DIR), on top of the DDS config")
      ->check(CLI::ExistingDirectory);
  app.add_option("--bin-dir", o.supervisor.bin_dir,
                 "where the programs are (default: beside this launcher)");
  app.add_option("--exit-with", o.supervisor.exit_with,
                 "when this service ends, stop the rest and exit with its code");
  app.add_option("--max-restarts", o.supervisor.max_restarts,
                 "restarts per service before giving up");
}

// The services named by --only, in its order; without it every service of no profile or of a
// profile asked for with --profile.
std::vector<launcher::ServiceSpec> only_services(std::vector<launcher::ServiceSpec> services,
                                                 const LaunchOptions& o) {
  if (o.only.empty()) {
    std::erase_if(services, [&](const launcher::ServiceSpec& s) {
      return !s.profiles.empty() &&
             std::none_of(s.profiles.begin(), s.profiles.end(), [&](const std::string& p) {
               return std::find(o.profiles.begin(), o.profiles.end(), p) != o.profiles.end();
             });
    });
    return services;
  }
  std::vector<launcher::ServiceSpec> kept;
  for (const auto& name : o.only) {
    const auto it = std::find_if(services.begin(), services.end(),
                                 [&](const auto& s) { return s.name == name; });
    if (it == services.end()) throw launcher::ComposeError(o.file + ": no service '" + name + "'");
    kept.push_back(*it);
  }
  return kept;
}

// Instances per service from --scale: SERVICE=N for one, N for every service that scales out.
std::map<std::string, int> replica_counts(const std::vector<std::string>& scale,
                                          const std::vector<launcher::ServiceSpec>& services) {
  std::map<std::string, int> counts;
  for (const auto& text : scale) {
    const auto eq = text.find('=');
    int n = 0;
    try {
      std::size_t used = 0;
      const std::string number = eq == std::string::npos ? text : text.substr(eq + 1);
      n = std::stoi(number, &used);
      if (used != number.size()) throw std::invalid_argument(number);
    } catch (const std::exception&) {
      throw launcher::ComposeError("--scale " + text + ": expected SERVICE=N or N");
    }
    if (eq != std::string::npos) {
      counts[text.substr(0, eq)] = n;
      continue;
    }
    for (const auto& s : services) {
      if (!s.replica_args.empty()) counts[s.name] = n;
    }
  }
  return counts;
}

// --extra SERVICE=ARGS: the words of ARGS appended to the command of each matching instance.
void append_extra_args(const std::vector<std::string>& extra,
                       std::vector<launcher::ServiceSpec>& services) {
  for (const auto& e : extra) {
    const auto eq = e.find('=');
    const auto name = e.substr(0, eq);
    bool matched = false;
    for (auto& s : services) {
      if (eq == std::string::npos || (s.name != name && s.base_name != name)) continue;
      std::istringstream words(e.substr(eq + 1));
      for (std::string w; words >> w;) s.command.push_back(w);
      matched = true;
    }
    if (!matched)
      throw launcher::ComposeError("--extra " + e + ": expected SERVICE=ARGS for a listed service");
  }
}

std::string dds_config_uri(const std::string& dds_config) {
  return dds_config.empty()
             ? (std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI")
                                              : "file://" + std::string(DATETHIN_SOURCE_DIR) +
                                                    "/deploy/cyclonedds-loopback.xml")
             : "file://" + std::filesystem::absolute(dds_config).string();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Start the services of deploy/docker-compose.yml as local processes: one log stream with "
      "service-name prefixes, restarts by each service's restart policy, Ctrl-C stops all",
      "datethin-launch"};
  runtime::add_program_info(app);
  LaunchOptions o;
  bool domain_given = false;
  o.supervisor.bin_dir = std::filesystem::canonical("/proc/self/exe").parent_path().string();
  add_options(app, o);
  try {
    app.parse(argc, argv);
    domain_given = app.count("--domain") > 0;
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? runtime::kExitOk : runtime::kExitUsage;
  }
  try {
    auto services = only_services(launcher::load_compose(o.file), o);
    const std::map<std::string, int> counts = replica_counts(o.scale, services);
    services = launcher::expand_replicas(services, counts);
    append_extra_args(o.extra, services);
    launcher::SupervisorOptions& options = o.supervisor;
    if (domain_given) options.domain = o.domain;
    options.dds_config_uri = dds_config_uri(o.dds_config);
    if (!o.secure_dir.empty()) {
      for (auto& s : services)
        s.dds_config_uri =
            launcher::secure_dds_uri(options.dds_config_uri, o.secure_dir, s.base_name);
    }
    launcher::Supervisor supervisor(std::move(services), options, std::cout);
    return supervisor.run();
  } catch (const launcher::ComposeError& e) {
    std::cerr << "datethin-launch: " << e.what() << "\n";
    return runtime::kExitUsage;
  }
}
