#include "datethin/dds/waitset.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <map>
#include <mutex>
#include <pthread.h>
#include <thread>

namespace datethin::dds {

GuardCondition::GuardCondition(dds_entity_t owner)
    : entity_(check_entity(dds_create_guardcondition(owner), "create guard condition")) {}
void GuardCondition::trigger() const { check(dds_set_guardcondition(entity_.handle(), true), "trigger guard"); }
void GuardCondition::reset() const { check(dds_set_guardcondition(entity_.handle(), false), "reset guard"); }
bool GuardCondition::triggered() const {
  bool value = false;
  check(dds_read_guardcondition(entity_.handle(), &value), "read guard");
  return value;
}

ReadCondition::ReadCondition(dds_entity_t reader)
    : entity_(check_entity(dds_create_readcondition(reader, DDS_ANY_STATE), "create read condition")) {}

WaitSet::WaitSet(dds_entity_t owner) : entity_(check_entity(dds_create_waitset(owner), "create waitset")) {}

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
  triggered.resize(static_cast<std::size_t>(std::min<dds_return_t>(n, static_cast<dds_return_t>(triggered.size()))));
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
}  // namespace

void Shutdown::install() {
  auto& s = state();
  {
    std::lock_guard lock(s.mutex);
    if (s.installed) return;
    s.installed = true;
  }
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int sig = 0;
    while (sigwait(&set, &sig) == 0) {
      state().signal = sig;
      fire();
    }
  }).detach();
}

bool Shutdown::requested() { return state().requested; }
void Shutdown::request() { fire(); }
int Shutdown::signal_received() { return state().signal; }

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
