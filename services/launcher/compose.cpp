#include "compose.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace datethin::launcher {

RestartPolicy parse_restart(const std::string& text, const std::string& where) {
  if (text == "no" || text.empty()) return RestartPolicy::no;
  if (text == "on-failure" || text.rfind("on-failure:", 0) == 0) return RestartPolicy::on_failure;
  if (text == "always") return RestartPolicy::always;
  if (text == "unless-stopped") return RestartPolicy::unless_stopped;
  throw ComposeError(where + ": restart '" + text +
                     "' is not one of no, on-failure, always, unless-stopped");
}

bool should_restart(RestartPolicy policy, bool signaled, int exit_code) {
  switch (policy) {
    case RestartPolicy::no:
      return false;
    case RestartPolicy::on_failure:
      return signaled || exit_code != 0;
    case RestartPolicy::always:
    case RestartPolicy::unless_stopped:
      return true;
  }
  return false;
}

std::vector<ServiceSpec> parse_compose(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ComposeError(origin + ": not valid YAML: " + e.what());
  }
  const auto services = root["services"];
  if (!services || !services.IsMap() || services.size() == 0)
    throw ComposeError(origin + ": no 'services' map");
  std::vector<ServiceSpec> out;
  for (const auto& entry : services) {
    ServiceSpec s;
    s.name = entry.first.as<std::string>();
    const std::string where = origin + ": service '" + s.name + "'";
    const auto& body = entry.second;
    const auto command = body["command"];
    if (!command) throw ComposeError(where + ": no command");
    try {
      if (command.IsSequence()) {
        for (const auto& c : command) s.command.push_back(c.as<std::string>());
      } else {
        std::istringstream words(command.as<std::string>());
        for (std::string w; words >> w;) s.command.push_back(w);
      }
      if (const auto restart = body["restart"])
        s.restart = parse_restart(restart.as<std::string>(), where);
      if (const auto env = body["environment"]) {
        if (env.IsMap()) {
          for (const auto& kv : env)
            s.environment[kv.first.as<std::string>()] = kv.second.as<std::string>();
        } else {
          for (const auto& kv : env) {
            const auto text = kv.as<std::string>();
            const auto eq = text.find('=');
            s.environment[text.substr(0, eq)] = eq == std::string::npos ? "" : text.substr(eq + 1);
          }
        }
      }
      if (const auto replica = body["x-replica-args"]) {
        if (!replica.IsSequence()) throw ComposeError(where + ": x-replica-args must be a list");
        for (const auto& a : replica) s.replica_args.push_back(a.as<std::string>());
      }
      if (const auto partner = body["x-scale-with"]) s.scale_with = partner.as<std::string>();
      if (const auto args = body["x-restart-args"]) {
        if (!args.IsSequence()) throw ComposeError(where + ": x-restart-args must be a list");
        for (const auto& a : args) s.restart_args.push_back(a.as<std::string>());
      }
      if (const auto profiles = body["profiles"]) {
        if (!profiles.IsSequence()) throw ComposeError(where + ": profiles must be a list");
        for (const auto& p : profiles) s.profiles.push_back(p.as<std::string>());
      }
      if (const auto codes = body["x-final-exit-codes"]) {
        if (!codes.IsSequence())
          throw ComposeError(where + ": x-final-exit-codes must be a list of exit codes");
        for (const auto& code : codes) s.final_exit_codes.push_back(code.as<int>());
      }
    } catch (const YAML::Exception& e) {
      throw ComposeError(where + ": " + e.what());
    }
    if (s.command.empty()) throw ComposeError(where + ": empty command");
    s.base_name = s.name;
    out.push_back(std::move(s));
  }
  return out;
}

namespace {
std::string substitute(std::string text, int k, int n) {
  for (const auto& [key, value] : {std::pair{std::string("{k}"), std::to_string(k)},
                                   std::pair{std::string("{n}"), std::to_string(n)}}) {
    for (auto at = text.find(key); at != std::string::npos;
         at = text.find(key, at + value.size())) {
      text.replace(at, key.size(), value);
    }
  }
  return text;
}
}  // namespace

std::vector<ServiceSpec> expand_replicas(const std::vector<ServiceSpec>& services,
                                         const std::map<std::string, int>& counts) {
  const auto count_of = [&](const std::string& name) {
    const auto it = counts.find(name);
    return it == counts.end() ? 1 : it->second;
  };
  for (const auto& [name, n] : counts) {
    const auto it = std::find_if(services.begin(), services.end(),
                                 [&name = name](const auto& s) { return s.name == name; });
    if (it == services.end()) throw ComposeError("--scale " + name + ": no such service");
    if (n < 1 || n > 64)
      throw ComposeError("--scale " + name + "=" + std::to_string(n) + ": need 1 to 64 instances");
    if (n > 1 && it->replica_args.empty()) {
      throw ComposeError(
          "--scale " + name +
          ": the service does not scale out (no x-replica-args in the compose file)");
    }
  }
  std::vector<ServiceSpec> out;
  for (const auto& s : services) {
    const int n = count_of(s.name);
    if (!s.scale_with.empty() && n != count_of(s.scale_with)) {
      throw ComposeError("--scale: " + s.name + " runs with " + s.scale_with +
                         " (x-scale-with): give both the same count (" + std::to_string(n) +
                         " and " + std::to_string(count_of(s.scale_with)) + ")");
    }
    if (n == 1) {
      out.push_back(s);
      continue;
    }
    for (int k = 1; k <= n; ++k) {
      ServiceSpec r = s;
      r.name = s.name + "-" + std::to_string(k);
      for (const auto& a : s.replica_args) r.command.push_back(substitute(a, k, n));
      out.push_back(std::move(r));
    }
  }
  return out;
}

std::string secure_dds_uri(const std::string& base_uri, const std::string& security_dir,
                           const std::string& identity) {
  namespace fs = std::filesystem;
  const fs::path fragment =
      fs::absolute(fs::path(security_dir) / "identities" / identity / "security.xml");
  if (!fs::is_regular_file(fragment)) {
    throw ComposeError("no DDS Security identity for '" + identity + "': " + fragment.string() +
                       " is missing (make it with deploy/security/make-security.sh " +
                       security_dir +
                       "; every service needs a row in deploy/security/topics-per-service)");
  }
  return (base_uri.empty() ? std::string() : base_uri + ",") + "file://" +
         fragment.lexically_normal().string();
}

std::vector<std::string> restart_arguments(const ServiceSpec& spec,
                                           std::int64_t first_start_wall_ns) {
  std::vector<std::string> out;
  const std::string key = "{first_start_wall_ns}";
  for (std::string a : spec.restart_args) {
    for (auto at = a.find(key); at != std::string::npos; at = a.find(key))
      a.replace(at, key.size(), std::to_string(first_start_wall_ns));
    out.push_back(std::move(a));
  }
  return out;
}

std::vector<ServiceSpec> load_compose(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ComposeError(path + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_compose(text.str(), path);
}

}  // namespace datethin::launcher
