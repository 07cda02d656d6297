#include "process.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace datethin::testkit {
namespace {
std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}
std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
ExitStatus decode(int status) {
  ExitStatus e;
  if (WIFEXITED(status)) {
    e.exited = true;
    e.code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    e.signal = WTERMSIG(status);
  }
  return e;
}
}  // namespace

DomainLease::DomainLease() {
  // The test process's own participants use the loopback config too (network rule).
  ::setenv("CYCLONEDDS_URI", loopback_config_uri().c_str(), 1);
  const auto dir = std::filesystem::temp_directory_path() / "datethin-test-domains";
  std::filesystem::create_directories(dir);
  // 0 is the default a person uses by hand; tests take 100..229.
  for (std::uint32_t id = 100; id < 230; ++id) {
    const auto path = dir / (std::to_string(id) + ".lock");
    const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      id_ = id;
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw std::runtime_error("no free DDS domain id for the test");
}

DomainLease::~DomainLease() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

std::string bin_path(const std::string& program) {
  return env_or("DATETHIN_BIN_DIR", DATETHIN_BIN_DIR_DEFAULT) + "/" + program;
}

std::string source_path(const std::string& relative) {
  return env_or("DATETHIN_SOURCE_DIR", DATETHIN_SOURCE_DIR_DEFAULT) + "/" + relative;
}

std::string loopback_config_uri() {
  return "file://" + source_path("deploy/cyclonedds-loopback.xml");
}

std::optional<std::string> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  for (std::string d; std::getline(dirs, d, ':');) {
    const auto candidate = std::filesystem::path(d) / name;
    if (!d.empty() && std::filesystem::exists(candidate)) return candidate.string();
  }
  return std::nullopt;
}

Process::Process(std::string program, std::vector<std::string> args,
                 std::optional<std::uint32_t> domain, LaunchOptions options)
    : program_(std::move(program)),
      logs_("datethin-" + std::filesystem::path(program_).filename().string()),
      out_path_((logs_ / "stdout.txt").string()),
      err_path_((logs_ / "stderr.txt").string()) {
  std::vector<std::string> argv_s{program_};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  if (domain) {
    argv_s.push_back("--domain");
    argv_s.push_back(std::to_string(*domain));
  }
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string uri =
      options.dds_config_uri.empty() ? loopback_config_uri() : options.dds_config_uri;
  const std::string netns_path = options.netns.empty() ? "" : "/run/netns/" + options.netns;

  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    // Child: own signal mask and handlers back to default, outputs to files, loopback DDS.
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    const int out = ::open(out_path_.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
    const int err = ::open(err_path_.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    const int devnull = ::open("/dev/null", O_RDONLY);
    ::dup2(devnull, 0);
    ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    if (!netns_path.empty()) {
      const int ns = ::open(netns_path.c_str(), O_RDONLY | O_CLOEXEC);
      if (ns < 0 || ::setns(ns, CLONE_NEWNET) != 0) {
        std::fprintf(stderr, "enter network namespace %s: %s\n", netns_path.c_str(),
                     std::strerror(errno));
        ::_exit(127);
      }
      ::close(ns);
    }
    ::execv(program_.c_str(), argv.data());
    std::fprintf(stderr, "exec %s: %s\n", program_.c_str(), std::strerror(errno));
    ::_exit(127);
  }
}

Process::~Process() {
  if (running()) (void)stop(std::chrono::milliseconds(1000));
  logs_.keep_if_failed();
}

bool Process::running() {
  if (status_ || pid_ <= 0) return false;
  int st = 0;
  const pid_t r = ::waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    status_ = decode(st);
    return false;
  }
  return r == 0;
}

std::optional<ExitStatus> Process::wait_for_exit(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() >= until) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return status_;
}

ExitStatus Process::stop(std::chrono::milliseconds grace) {
  const auto start = std::chrono::steady_clock::now();
  for (const int sig : {SIGINT, SIGTERM}) {
    if (!running()) break;
    ::kill(pid_, sig);
    if (wait_for_exit(grace)) break;
  }
  if (running()) {
    ::kill(pid_, SIGKILL);
    (void)wait_for_exit(std::chrono::milliseconds(5000));
  }
  last_stop_ = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - start);
  return status_.value_or(ExitStatus{});
}

void Process::kill9() {
  if (running()) {
    ::kill(pid_, SIGKILL);
    (void)wait_for_exit(std::chrono::milliseconds(5000));
  }
}

std::string Process::stdout_text() const {
  return read_file(out_path_);
}
std::string Process::stderr_text() const {
  return read_file(err_path_);
}

bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= until) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

ExitStatus run_to_end(const std::string& program, const std::vector<std::string>& args,
                      std::optional<std::uint32_t> domain, std::chrono::milliseconds timeout,
                      std::string* out, std::string* err, LaunchOptions options) {
  Process p(program, args, domain, std::move(options));
  auto st = p.wait_for_exit(timeout);
  ExitStatus result = st ? *st : p.stop();
  if (out) *out = p.stdout_text();
  if (err) *err = p.stderr_text();
  return result;
}

}  // namespace datethin::testkit
