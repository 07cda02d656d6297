#include "compose.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace datethin::launcher {

RestartPolicy parse_restart(const std::string& text, const std::string& where) {
  if (text == "no" || text.empty()) return RestartPolicy::No;
  if (text == "on-failure" || text.rfind("on-failure:", 0) == 0) return RestartPolicy::OnFailure;
  if (text == "always") return RestartPolicy::Always;
  if (text == "unless-stopped") return RestartPolicy::UnlessStopped;
  throw ComposeError(where + ": restart '" + text + "' is not one of no, on-failure, always, unless-stopped");
}

bool should_restart(RestartPolicy policy, bool signaled, int exit_code) {
  switch (policy) {
    case RestartPolicy::No: return false;
    case RestartPolicy::OnFailure: return signaled || exit_code != 0;
    case RestartPolicy::Always:
    case RestartPolicy::UnlessStopped: return true;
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
  if (!services || !services.IsMap() || services.size() == 0) throw ComposeError(origin + ": no 'services' map");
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
      if (const auto restart = body["restart"]) s.restart = parse_restart(restart.as<std::string>(), where);
      if (const auto env = body["environment"]) {
        if (env.IsMap()) {
          for (const auto& kv : env) s.environment[kv.first.as<std::string>()] = kv.second.as<std::string>();
        } else {
          for (const auto& kv : env) {
            const auto text = kv.as<std::string>();
            const auto eq = text.find('=');
            s.environment[text.substr(0, eq)] = eq == std::string::npos ? "" : text.substr(eq + 1);
          }
        }
      }
    } catch (const YAML::Exception& e) {
      throw ComposeError(where + ": " + e.what());
    }
    if (s.command.empty()) throw ComposeError(where + ": empty command");
    out.push_back(std::move(s));
  }
  return out;
}

std::string secure_dds_uri(const std::string& base_uri, const std::string& security_dir, const std::string& identity) {
  namespace fs = std::filesystem;
  const fs::path fragment = fs::absolute(fs::path(security_dir) / "identities" / identity / "security.xml");
  if (!fs::is_regular_file(fragment)) {
    throw ComposeError("no DDS Security identity for '" + identity + "': " + fragment.string() +
                       " is missing (make it with deploy/security/make-security.sh " + security_dir +
                       "; every service needs a row in deploy/security/topics-per-service)");
  }
  return (base_uri.empty() ? std::string() : base_uri + ",") + "file://" + fragment.lexically_normal().string();
}

std::vector<ServiceSpec> load_compose(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ComposeError(path + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_compose(text.str(), path);
}

}  // namespace datethin::launcher
