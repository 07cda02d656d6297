#include "datethin/dds/waitset.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace datethin::dds {

GuardCondition::GuardCondition(dds_entity_t owner)
    : entity_(check_entity(dds_create_guardcondition(owner), "create guard condition")) {}
void GuardCondition::trigger() const {
  check(dds_set_guardcondition(entity_.handle(), true), "trigger guard");
}
void GuardCondition::reset() const {
  check(dds_set_guardcondition(entity_.handle(), false), "reset guard");
}
bool GuardCondition::triggered() const {
  bool value = false;
  check(dds_read_guardcondition(entity_.handle(), &value), "read guard");
  return value;
}

ReadCondition::ReadCondition(dds_entity_t reader)
    : entity_(
          check_entity(dds_create_readcondition(reader, DDS_ANY_STATE), "create read condition")) {}

WaitSet::WaitSet(dds_entity_t owner)
    : entity_(check_entity(dds_create_waitset(owner), "create waitset")) {}

void WaitSet::attach(dds_entity_t entity, dds_attach_t token) {
  check(dds_waitset_attach(entity_.handle(), entity, token), "attach to waitset");
  attached_.push_back(entity);
}

void WaitSet::detach(dds_entity_t entity) {
  check(dds_waitset_detach(entity_.handle(), entity), "detach from waitset");
  attached_.erase(std::remove(attached_.begin(), attached_.end(), entity), attached_.end());
}

std::vector<dds_attach_t> WaitSet::wait(std::chrono::nanoseconds timeout) const {
  std::vector<dds_attach_t> triggered(attached_.size() + 1);
  const dds_return_t n = check(
      dds_waitset_wait(entity_.handle(), triggered.data(), triggered.size(),
                       static_cast<dds_duration_t>(std::max<std::int64_t>(0, timeout.count()))),
      "waitset wait");
  triggered.resize(static_cast<std::size_t>(
      std::min<dds_return_t>(n, static_cast<dds_return_t>(triggered.size()))));
  return triggered;
}

namespace {
struct ShutdownState {
  std::mutex mutex;
  std::map<int, dds_entity_t> guards;
  int next_id = 1;
  std::atomic<bool> requested{false};
  std::atomic<int> signal{0};
  bool installed = false;
};
ShutdownState& state() {
  static ShutdownState s;
  return s;
}
void fire() {
  auto& s = state();
  s.requested = true;
  std::lock_guard lock(s.mutex);
  for (const auto& [id, guard] : s.guards) (void)dds_set_guardcondition(guard, true);
}

// The handler only writes the signal number into a pipe (write is async-signal-safe); the waiter
// thread does the work. Why a handler at all, when install() blocks the signals: a library may
// start threads before main runs (OpenBLAS's pthread build, which OpenCV pulls in, does so in its
// constructor), and those threads have the signals unblocked. Without a handler, a SIGINT the
// kernel hands to one of them takes the default action and kills the process.
int shutdown_pipe_write_end = -1;

extern "C" void on_shutdown_signal(int sig) {
  const int saved_errno = errno;
  const auto byte = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t n = ::write(shutdown_pipe_write_end, &byte, 1);
  errno = saved_errno;
}

}  // namespace

void Shutdown::install() {
  auto& s = state();
  {
    std::lock_guard lock(s.mutex);
    if (s.installed) return;
    s.installed = true;
  }
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("Shutdown: pipe2 failed");
  shutdown_pipe_write_end = fds[1];
  struct sigaction action {};
  action.sa_handler = on_shutdown_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  // Threads made from here on (DDS's, the node's) inherit the mask and are never interrupted;
  // the waiter unblocks the signals for itself, so some thread always takes them.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set, read_end = fds[0]] {
    pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
    unsigned char byte = 0;
    for (;;) {
      const ssize_t n = ::read(read_end, &byte, 1);
      if (n == 1) {
        state().signal = byte;
        fire();
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        return;
      }
    }
  }).detach();
}

bool Shutdown::requested() {
  return state().requested;
}
void Shutdown::request() {
  fire();
}
int Shutdown::signal_received() {
  return state().signal;
}

int Shutdown::add_guard(dds_entity_t guard) {
  auto& s = state();
  std::lock_guard lock(s.mutex);
  const int id = s.next_id++;
  s.guards[id] = guard;
  if (s.requested) (void)dds_set_guardcondition(guard, true);
  return id;
}

void Shutdown::remove_guard(int id) {
  auto& s = state();
  std::lock_guard lock(s.mutex);
  s.guards.erase(id);
}

}  // namespace datethin::dds
