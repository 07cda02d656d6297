#pragma once
// The service list of deploy/docker-compose.yml, as the launcher needs it.

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace datethin::launcher {

class ComposeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class RestartPolicy { No, OnFailure, Always, UnlessStopped };

struct ServiceSpec {
  std::string name;
  std::vector<std::string> command;  // program first
  RestartPolicy restart = RestartPolicy::No;
  std::map<std::string, std::string> environment;
  std::string dds_config_uri;  // when set, this service's CYCLONEDDS_URI instead of the launcher's
};

// Parses the compose file (YAML, anchors and merge keys allowed). Errors name the file and service.
std::vector<ServiceSpec> load_compose(const std::string& path);
std::vector<ServiceSpec> parse_compose(const std::string& yaml_text, const std::string& origin);

// CYCLONEDDS_URI for `identity` in a secure stack: `base_uri` (the loopback config) followed by the
// identity's DDS Security fragment, `security_dir`/identities/<identity>/security.xml, as made by
// deploy/security/make-security.sh. Throws ComposeError when that fragment is missing.
std::string secure_dds_uri(const std::string& base_uri, const std::string& security_dir, const std::string& identity);

RestartPolicy parse_restart(const std::string& text, const std::string& where);
// Whether a service that ended with `exit_code` (or was killed: `signaled`) should start again.
bool should_restart(RestartPolicy policy, bool signaled, int exit_code);

}  // namespace datethin::launcher
