#pragma once
// Runs a set of services as child processes: prefixes every output line with the service name,
// restarts by policy (with back-off and a limit), and stops everything on SIGINT/SIGTERM:
// SIGINT to each child, then SIGTERM, then SIGKILL. Single-threaded: poll() over the children's
// pipes and a signalfd.

#include "compose.hpp"

#include <sys/types.h>
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace datethin::launcher {

struct SupervisorOptions {
  std::string bin_dir;                  // where programs are
  std::optional<std::uint32_t> domain;  // appended as --domain N
  std::string dds_config_uri;           // CYCLONEDDS_URI for every child
  std::string exit_with;                // when this service ends, stop the rest and return its code
  int max_restarts = 5;                 // per service
  std::chrono::milliseconds stop_grace{3000};
};

class Supervisor {
 public:
  Supervisor(std::vector<ServiceSpec> services, SupervisorOptions options, std::ostream& out);
  // Blocks until a stop signal, or every service ended for good, or `exit_with` ended.
  // Returns 0 when everything ended cleanly, else the first failing exit code (or exit_with's).
  int run();

 private:
  struct Child {
    ServiceSpec spec;
    pid_t pid = -1;
    int out_fd = -1, err_fd = -1;
    std::string out_buffer, err_buffer;
    int restarts = 0;
    std::int64_t first_start_wall_ns = 0;
    bool done = false;  // ended and will not restart
    int last_code = 0;
    std::chrono::steady_clock::time_point restart_at{};
    bool restart_pending = false;
  };

  void start(Child& c);
  void reap();
  void stop_all();
  void pump(Child& c, int fd, std::string& buffer);
  void say(const std::string& who, const std::string& line);

  std::vector<ServiceSpec> services_;
  SupervisorOptions options_;
  std::ostream& out_;
  std::vector<Child> children_;
};

}  // namespace datethin::launcher
