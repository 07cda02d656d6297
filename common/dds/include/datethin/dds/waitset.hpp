#pragma once
// Waitsets and conditions, and the guard that ends every loop on SIGINT or SIGTERM.

#include "datethin/dds/entity.hpp"

#include <chrono>
#include <functional>
#include <vector>

namespace datethin::dds {

class GuardCondition {
 public:
  explicit GuardCondition(dds_entity_t owner);
  void trigger() const;
  void reset() const;
  [[nodiscard]] bool triggered() const;
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

// Triggers when `reader` has any sample (any sample, view and instance state).
class ReadCondition {
 public:
  explicit ReadCondition(dds_entity_t reader);
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

class WaitSet {
 public:
  explicit WaitSet(dds_entity_t owner);
  // `token` comes back from wait() when `entity` triggers.
  void attach(dds_entity_t entity, dds_attach_t token);
  void detach(dds_entity_t entity);
  // Tokens of the triggered entities; empty on timeout.
  [[nodiscard]] std::vector<dds_attach_t> wait(std::chrono::nanoseconds timeout) const;
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
  std::vector<dds_entity_t> attached_;
};

// Process-wide shutdown on SIGINT/SIGTERM. install() (call it first in main) installs a handler
// that only writes the signal number into a pipe, blocks both signals in the calling thread (so
// threads made later inherit the mask), and starts one thread that reads the pipe and triggers
// every registered guard. No work runs in the handler; threads a library started before main
// (OpenBLAS) take the signal through the same handler instead of dying of it.
class Shutdown {
 public:
  static void install();
  [[nodiscard]] static bool requested();
  static void request();  // programmatic stop, same path as a signal
  // The guard is triggered on shutdown; returns an id for remove().
  static int add_guard(dds_entity_t guard);
  static void remove_guard(int id);
  static int signal_received();  // 0 when none
};

}  // namespace datethin::dds
