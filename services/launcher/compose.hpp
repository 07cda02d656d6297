#pragma once
// The service list of deploy/docker-compose.yml, as the launcher needs it.

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace datethin::launcher {

class ComposeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class RestartPolicy { no, on_failure, always, unless_stopped };

struct ServiceSpec {
  std::string name;
  std::vector<std::string> command;  // program first
  RestartPolicy restart = RestartPolicy::no;
  std::map<std::string, std::string> environment;
  // Scale-out (x-replica-args): appended to replica K of N when the service runs N > 1 times,
  // with {k} and {n} replaced; empty: the service does not scale out.
  std::vector<std::string> replica_args;
  std::string scale_with;  // x-scale-with: a service that must run as many replicas (planner and
                           // arms pair up)
  std::string base_name;   // the compose name; `name` is NAME-K for a replica
  std::string dds_config_uri;  // when set, this service's CYCLONEDDS_URI instead of the launcher's
  // Faults (docs/services.md): x-restart-args are appended when the launcher restarts the service,
  // with {first_start_wall_ns} replaced (the wall time of its first start, ns); an exit code in
  // x-final-exit-codes is an answer, not a failure: the service is not restarted for it.
  std::vector<std::string> restart_args;
  std::vector<int> final_exit_codes;
  // Compose profiles: a service with any starts only when one of them is asked for (--profile) or
  // the service is named (--only), as docker compose does.
  std::vector<std::string> profiles;
};

// Runs the services with replica_args `counts[name]` times (absent: once): replica K of N is named
// NAME-K and gets its replica_args. Errors: a count for an unknown service or one that does not
// scale out, counts outside 1..64, a scale_with partner with another count.
std::vector<ServiceSpec> expand_replicas(const std::vector<ServiceSpec>& services,
                                         const std::map<std::string, int>& counts);

// Parses the compose file (YAML, anchors and merge keys allowed). Errors name the file and service.
std::vector<ServiceSpec> load_compose(const std::string& path);
std::vector<ServiceSpec> parse_compose(const std::string& yaml_text, const std::string& origin);

// CYCLONEDDS_URI for `identity` in a secure stack: `base_uri` (the loopback config) followed by the
// identity's DDS Security fragment, `security_dir`/identities/<identity>/security.xml, as made by
// deploy/security/make-security.sh. Throws ComposeError when that fragment is missing.
std::string secure_dds_uri(const std::string& base_uri, const std::string& security_dir,
                           const std::string& identity);

RestartPolicy parse_restart(const std::string& text, const std::string& where);
// Whether a service that ended with `exit_code` (or was killed: `signaled`) should start again.
bool should_restart(RestartPolicy policy, bool signaled, int exit_code);
// x-restart-args of `spec` for a restart of a service first started at `first_start_wall_ns`.
std::vector<std::string> restart_arguments(const ServiceSpec& spec,
                                           std::int64_t first_start_wall_ns);

}  // namespace datethin::launcher
