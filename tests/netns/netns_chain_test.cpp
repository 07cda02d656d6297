// The whole chain with the services on three "hosts": network namespaces this test makes, each
// with one veth into a bridge in a fourth (hub) namespace, addresses 10.77.0.1-3/24, and Cyclone
// DDS on each host's own interface with unicast peers only (deploy/cyclonedds-unicast.xml.in
// through deploy/make-unicast-config.sh, the config a real multi-host deployment uses):
//   host a: bunch-generator, recorder     host b: sensor-fusion, meta-mapper
//   host c: tdmp-planner, arm-sim
// The check is the topic-level whole-chain check (tests/integration/kit/chain.hpp). Needs root
// and `ip` (iproute2); without them it says why and skips. The namespaces carry this process's id
// in their names; they are deleted at the end, and ones a killed earlier run left are deleted at
// the start.
#include "chain.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace datethin::testkit;
namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "dtns-";  // dtns-<role>-<pid>

struct CommandResult {
  int code = -1;       // exit code, -1 when it did not exit normally
  std::string output;  // stdout and stderr
};

// Runs argv[0] (searched on PATH) to its end with stdout and stderr captured; no shell.
CommandResult run_command(const std::vector<std::string>& argv) {
  std::vector<std::string> copy = argv;  // argv for exec, made before fork
  std::vector<char*> args;
  for (auto& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::execvp(args[0], args.data());
    std::fprintf(stderr, "exec %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(fds[1]);
  CommandResult r;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    r.output.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  return r;
}

std::string joined(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

// Throws with the command and its output when it fails.
void must(const std::vector<std::string>& argv) {
  const auto r = run_command(argv);
  if (r.code != 0)
    throw std::runtime_error(joined(argv) + " failed (" + std::to_string(r.code) +
                             "): " + r.output);
}

bool have_ip() {
  return run_command({"ip", "-V"}).code == 0;
}

// Namespaces named by an earlier run of this test whose process is gone (killed before cleanup),
// with what still runs in them.
void delete_stale_namespaces() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/run/netns", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(kPrefix, 0) != 0) continue;
    const auto dash = name.rfind('-');
    const pid_t owner = static_cast<pid_t>(std::atol(name.c_str() + dash + 1));
    if (owner > 0 && owner != ::getpid() && ::kill(owner, 0) != 0 && errno == ESRCH) {
      // Services that killed run started in it are orphans now: end them by pid.
      std::istringstream pids(run_command({"ip", "netns", "pids", name}).output);
      for (long p = 0; pids >> p;) {
        if (p > 1) ::kill(static_cast<pid_t>(p), SIGKILL);
      }
      (void)run_command({"ip", "netns", "delete", name});
    }
  }
}

// Three hosts (namespaces) on one bridged segment; deletes everything it made on destruction
// (the processes in the hosts are stopped before: declare the Processes after this).
class Hosts {
 public:
  struct Host {
    std::string netns;
    std::string address;
    std::string dds_config_uri;
  };

  // Throws std::runtime_error with the failing `ip` command; `first_error` holds the output of a
  // failing first `ip netns add` (no permission to make namespaces here), which callers skip on.
  Hosts(const std::vector<std::string>& roles, const fs::path& dir, std::string* first_error) {
    const std::string pid = std::to_string(::getpid());
    hub_ = kPrefix + std::string("hub-") + pid;
    const auto added = run_command({"ip", "netns", "add", hub_});
    if (added.code != 0) {
      *first_error = "ip netns add " + hub_ + ": " + added.output;
      hub_.clear();
      return;
    }
    made_.push_back(hub_);
    try {
      connect(roles, dir, pid);
    } catch (...) {
      remove();  // the destructor does not run when the constructor throws
      throw;
    }
  }
  ~Hosts() { remove(); }
  Hosts(const Hosts&) = delete;
  Hosts& operator=(const Hosts&) = delete;

  [[nodiscard]] bool made() const { return !hub_.empty(); }
  [[nodiscard]] const Host& host(const std::string& role) const { return hosts_.at(role); }

  static std::string source_dir() {
    const char* v = std::getenv("DATETHIN_SOURCE_DIR");
    return v && *v ? v : DATETHIN_SOURCE_DIR_DEFAULT;
  }

 private:
  void connect(const std::vector<std::string>& roles, const fs::path& dir, const std::string& pid) {
    must({"ip", "-n", hub_, "link", "add", "br0", "type", "bridge"});
    must({"ip", "-n", hub_, "link", "set", "br0", "up"});
    std::vector<std::string> peers;
    for (std::size_t i = 0; i < roles.size(); ++i)
      peers.push_back("10.77.0." + std::to_string(i + 1));
    for (std::size_t i = 0; i < roles.size(); ++i) {
      Host h{kPrefix + roles[i] + "-" + pid, peers[i], ""};
      must({"ip", "netns", "add", h.netns});
      made_.push_back(h.netns);
      // One veth pair: "eth0" in the host, "v-<role>" on the hub's bridge.
      const std::string hub_end = "v-" + roles[i];
      must({"ip", "-n", hub_, "link", "add", hub_end, "type", "veth", "peer", "name", "eth0",
            "netns", h.netns});
      must({"ip", "-n", hub_, "link", "set", hub_end, "master", "br0"});
      must({"ip", "-n", hub_, "link", "set", hub_end, "up"});
      must({"ip", "-n", h.netns, "addr", "add", h.address + "/24", "dev", "eth0"});
      must({"ip", "-n", h.netns, "link", "set", "eth0", "up"});
      must({"ip", "-n", h.netns, "link", "set", "lo", "up"});
      // The deployment's config generator, as on a real host.
      const fs::path xml = dir / ("cyclonedds-" + roles[i] + ".xml");
      std::vector<std::string> cmd{source_dir() + "/deploy/make-unicast-config.sh",
                                   "--address",
                                   h.address,
                                   "--max-participants",
                                   "20",
                                   "--out",
                                   xml.string()};
      for (const auto& p : peers) {
        cmd.push_back("--peer");
        cmd.push_back(p);
      }
      must(cmd);
      h.dds_config_uri = "file://" + xml.string();
      hosts_[roles[i]] = h;
    }
  }
  void remove() {
    for (auto it = made_.rbegin(); it != made_.rend(); ++it)
      (void)run_command({"ip", "netns", "delete", *it});
    made_.clear();
  }

  std::string hub_;
  std::vector<std::string> made_;
  std::map<std::string, Host> hosts_;
};

// Which host each service runs on.
const std::map<std::string, std::string> kHostOf = {
    {"bunch-generator", "a"}, {"recorder", "a"},     {"sensor-fusion", "b"},
    {"meta-mapper", "b"},     {"tdmp-planner", "c"}, {"arm-sim", "c"},
};

}  // namespace

TEST(NetnsChain, ServicesOnThreeHostsWithUnicastPeersCompleteTheWholeChain) {
  if (::geteuid() != 0)
    GTEST_SKIP() << "needs root to make network namespaces (ip netns add); not root here";
  if (!have_ip())
    GTEST_SKIP() << "needs `ip` (Debian package iproute2) on PATH to make network namespaces";
  delete_stale_namespaces();

  DomainLease lease;
  const ChainRun run = prepare_chain("datethin-netns-tests", lease.id());
  ASSERT_FALSE(HasFailure());
  std::string cannot;
  const Hosts hosts({"a", "b", "c"}, run.dir, &cannot);
  if (!hosts.made()) GTEST_SKIP() << "cannot make network namespaces here: " << cannot;

  ASSERT_NO_FATAL_FAILURE(run_chain(run, [&](const std::string& service) {
    const auto& h = hosts.host(kHostOf.at(service));
    return LaunchOptions{.netns = h.netns, .dds_config_uri = h.dds_config_uri};
  }));
  check_chain(run);
}
