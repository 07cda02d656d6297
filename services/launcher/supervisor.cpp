#include "supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>
#include <ostream>

namespace datethin::launcher {

Supervisor::Supervisor(std::vector<ServiceSpec> services, SupervisorOptions options,
                       std::ostream& out)
    : services_(std::move(services)), options_(std::move(options)), out_(out) {
  for (auto& s : services_) {
    Child c;
    c.spec = s;
    children_.push_back(std::move(c));
  }
}

void Supervisor::say(const std::string& who, const std::string& line) {
  std::size_t width = 0;
  for (const auto& c : children_) width = std::max(width, c.spec.name.size());
  std::string name = who;
  name.resize(std::max(width, std::string("launcher").size()), ' ');
  out_ << name << " | " << line << "\n" << std::flush;
}

void Supervisor::start(Child& c) {
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0) {
    say("launcher", "cannot create pipes for " + c.spec.name + ": " + std::strerror(errno));
    c.done = true;
    c.last_code = 1;
    return;
  }
  std::vector<std::string> args = c.spec.command;
  if (c.first_start_wall_ns == 0) {
    timespec now{};
    ::clock_gettime(CLOCK_REALTIME, &now);
    c.first_start_wall_ns = static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  } else {
    for (auto& a : restart_arguments(c.spec, c.first_start_wall_ns)) args.push_back(std::move(a));
  }
  const std::string program =
      args[0].find('/') == std::string::npos ? options_.bin_dir + "/" + args[0] : args[0];
  if (options_.domain) {
    args.push_back("--domain");
    args.push_back(std::to_string(*options_.domain));
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const pid_t pid = ::fork();
  if (pid == 0) {
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    for (const auto& [k, v] : c.spec.environment) {
      if (k != "CYCLONEDDS_URI")
        ::setenv(k.c_str(), v.c_str(), 1);  // the launcher decides DDS config
    }
    const std::string& uri =
        c.spec.dds_config_uri.empty() ? options_.dds_config_uri : c.spec.dds_config_uri;
    if (!uri.empty()) ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    ::execv(program.c_str(), argv.data());
    std::fprintf(stderr, "cannot start %s: %s\n", program.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (pid < 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    say("launcher", "fork failed for " + c.spec.name);
    c.done = true;
    c.last_code = 1;
    return;
  }
  c.pid = pid;
  c.out_fd = out_pipe[0];
  c.err_fd = err_pipe[0];
  say("launcher", "started " + c.spec.name + " (pid " + std::to_string(pid) + "): " + program);
}

void Supervisor::pump(Child& c, int fd, std::string& buffer) {
  char chunk[4096];
  const ssize_t n = ::read(fd, chunk, sizeof chunk);
  if (n <= 0) {
    if (!buffer.empty()) say(c.spec.name, buffer);
    buffer.clear();
    ::close(fd);
    (fd == c.out_fd ? c.out_fd : c.err_fd) = -1;
    return;
  }
  buffer.append(chunk, static_cast<std::size_t>(n));
  for (std::size_t nl; (nl = buffer.find('\n')) != std::string::npos;) {
    say(c.spec.name, buffer.substr(0, nl));
    buffer.erase(0, nl + 1);
  }
}

void Supervisor::reap() {
  for (int status = 0;;) {
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid <= 0) return;
    for (auto& c : children_) {
      if (c.pid != pid) continue;
      c.pid = -1;
      const bool signaled = WIFSIGNALED(status);
      c.last_code = signaled ? 128 + WTERMSIG(status) : WEXITSTATUS(status);
      say("launcher",
          c.spec.name + (signaled ? " killed by signal " + std::to_string(WTERMSIG(status))
                                  : " exited with code " + std::to_string(c.last_code)));
      const bool final_answer =
          !signaled && std::find(c.spec.final_exit_codes.begin(), c.spec.final_exit_codes.end(),
                                 c.last_code) != c.spec.final_exit_codes.end();
      if (final_answer) {
        c.done = true;
        continue;
      }
      if (should_restart(c.spec.restart, signaled, c.last_code) &&
          c.restarts < options_.max_restarts) {
        ++c.restarts;
        const auto backoff = std::chrono::milliseconds(250 << std::min(c.restarts, 5));
        c.restart_pending = true;
        c.restart_at = std::chrono::steady_clock::now() + backoff;
        say("launcher", "restarting " + c.spec.name + " in " + std::to_string(backoff.count()) +
                            " ms (restart " + std::to_string(c.restarts) + " of " +
                            std::to_string(options_.max_restarts) + ")");
      } else {
        if (c.restarts >= options_.max_restarts &&
            should_restart(c.spec.restart, signaled, c.last_code)) {
          say("launcher",
              c.spec.name + " gave up after " + std::to_string(c.restarts) + " restarts");
        }
        c.done = true;
      }
    }
  }
}

void Supervisor::stop_all() {
  for (const int sig : {SIGINT, SIGTERM, SIGKILL}) {
    bool any = false;
    for (auto& c : children_) {
      c.restart_pending = false;
      if (c.pid > 0) {
        ::kill(c.pid, sig);
        any = true;
      }
    }
    if (!any) return;
    const auto until = std::chrono::steady_clock::now() + options_.stop_grace;
    while (std::chrono::steady_clock::now() < until) {
      reap();
      for (auto& c : children_) c.restart_pending = false;
      if (std::none_of(children_.begin(), children_.end(),
                       [](const Child& c) { return c.pid > 0; }))
        break;
      // Keep draining output so children blocked on a full pipe can exit.
      for (auto& c : children_) {
        for (int* fd : {&c.out_fd, &c.err_fd}) {
          if (*fd < 0) continue;
          pollfd p{*fd, POLLIN, 0};
          if (::poll(&p, 1, 0) > 0) pump(c, *fd, fd == &c.out_fd ? c.out_buffer : c.err_buffer);
        }
      }
      ::usleep(10000);
    }
  }
}

int Supervisor::run() {
  sigset_t mask;
  sigemptyset(&mask);
  sigaddset(&mask, SIGINT);
  sigaddset(&mask, SIGTERM);
  sigaddset(&mask, SIGCHLD);
  ::sigprocmask(SIG_BLOCK, &mask, nullptr);
  const int sfd = ::signalfd(-1, &mask, SFD_CLOEXEC);

  for (auto& c : children_) start(c);
  int result = 0;
  bool stopping = false;
  while (!stopping) {
    std::vector<pollfd> fds{{sfd, POLLIN, 0}};
    std::vector<std::pair<Child*, int>> owners{{nullptr, sfd}};
    for (auto& c : children_) {
      for (const int fd : {c.out_fd, c.err_fd}) {
        if (fd >= 0) {
          fds.push_back({fd, POLLIN, 0});
          owners.emplace_back(&c, fd);
        }
      }
    }
    (void)::poll(fds.data(), fds.size(), 100);
    for (std::size_t i = 1; i < fds.size(); ++i) {
      if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) {
        auto* c = owners[i].first;
        pump(*c, owners[i].second, owners[i].second == c->out_fd ? c->out_buffer : c->err_buffer);
      }
    }
    if (fds[0].revents & POLLIN) {
      signalfd_siginfo info{};
      while (::read(sfd, &info, sizeof info) == sizeof info) {
        if (info.ssi_signo == SIGINT || info.ssi_signo == SIGTERM) {
          say("launcher", std::string("received ") +
                              (info.ssi_signo == SIGINT ? "SIGINT" : "SIGTERM") +
                              ": stopping every service");
          stopping = true;
        }
        break;
      }
    }
    reap();
    const auto now = std::chrono::steady_clock::now();
    for (auto& c : children_) {
      if (c.restart_pending && now >= c.restart_at && !stopping) {
        c.restart_pending = false;
        start(c);
      }
      if (!options_.exit_with.empty() && c.spec.name == options_.exit_with && c.done && !stopping) {
        say("launcher", c.spec.name + " ended: stopping the rest");
        result = c.last_code;
        stopping = true;
      }
    }
    if (std::all_of(children_.begin(), children_.end(), [](const Child& c) { return c.done; }))
      break;
  }
  stop_all();
  ::close(sfd);
  if (options_.exit_with.empty()) {
    for (const auto& c : children_) {
      if (c.done && c.last_code != 0 && !stopping) return c.last_code;
    }
  }
  say("launcher", "all services stopped");
  return result;
}

}  // namespace datethin::launcher
