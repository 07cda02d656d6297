#pragma once
// Topic-level test kit: start real programs with fork/exec (no shell) in their own DDS domain with
// the loopback config, stop them with SIGINT, then SIGTERM, then SIGKILL, and read their exit code.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <sys/types.h>

#include "datethin/test_support/temp_dir.hpp"

namespace datethin::testkit {

// Also points this process at the loopback DDS config.
// A DDS domain id no other running test holds (an exclusive lock file per id), released on
// destruction, so tests can run in parallel without hearing each other.
class DomainLease {
 public:
  DomainLease();
  ~DomainLease();
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;
  [[nodiscard]] std::uint32_t id() const { return id_; }

 private:
  std::uint32_t id_ = 0;
  int fd_ = -1;
};

// The build's bin/ folder and the source tree, from the environment CTest sets.
std::string bin_path(const std::string& program);
std::string source_path(const std::string& relative);  // a file of the source tree
std::string loopback_config_uri();
// `name` in a folder of PATH (the kit starts programs by path); nullopt when none has it.
std::optional<std::string> find_on_path(const std::string& name);

struct ExitStatus {
  bool exited = false;  // normal exit
  int code = -1;        // exit code when exited
  int signal = 0;       // terminating signal otherwise
};

// Where a started program runs: by default in this network namespace on the loopback DDS config.
struct LaunchOptions {
  std::string netns;  // a named network namespace (/run/netns/NAME, `ip netns add`) to enter
  std::string dds_config_uri;  // CYCLONEDDS_URI for the program (default: the loopback config)
};

class Process {
 public:
  // Starts `program` (a path) with `args`; stdout and stderr go to files in a temp folder of its
  // own, removed with the Process unless the running test has failed (then it says where).
  // `--domain N` is appended when `domain` is given.
  Process(std::string program, std::vector<std::string> args, std::optional<std::uint32_t> domain,
          LaunchOptions options = {});
  ~Process();  // stops the process if it still runs
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] bool running();
  // SIGINT, wait `grace`; SIGTERM, wait `grace`; SIGKILL. Returns how it ended.
  ExitStatus stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  void kill9();
  std::optional<ExitStatus> wait_for_exit(std::chrono::milliseconds timeout);
  [[nodiscard]] std::string stdout_text() const;
  [[nodiscard]] std::string stderr_text() const;
  // Time from the stop signal to exit, of the last stop().
  [[nodiscard]] std::chrono::milliseconds last_stop_duration() const { return last_stop_; }

 private:
  std::string program_;
  pid_t pid_ = -1;
  std::optional<ExitStatus> status_;
  test_support::TempDir logs_;
  std::string out_path_, err_path_;
  std::chrono::milliseconds last_stop_{0};
};

// Polls `done` every 20 ms until it holds or `timeout` passes (for conditions no DDS status
// signals, such as a file appearing or a line in a log). Returns done().
bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout);

// Runs a program to completion (with a timeout after which it is killed).
ExitStatus run_to_end(const std::string& program, const std::vector<std::string>& args,
                      std::optional<std::uint32_t> domain, std::chrono::milliseconds timeout,
                      std::string* out = nullptr, std::string* err = nullptr,
                      LaunchOptions options = {});

}  // namespace datethin::testkit
