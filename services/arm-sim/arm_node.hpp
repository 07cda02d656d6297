#pragma once
// arm-sim's node: one instance is one arm. Trajectory, TaskCancel, SafetyStop and BunchTruth in;
// ArmState every control period, TaskOutcome at the end of every task, SimClock when it owns the
// clock. The decisions are ArmLogic's (arm_logic.hpp); the node runs the control schedule on the
// clock, owns that clock with --rate-factor, and publishes what the logic asks for.

#include "arm_logic.hpp"

#include "datethin/dds/node.hpp"
#include "datethin/runtime/config.hpp"

#include <optional>
#include <string>

namespace datethin::armsim {

struct ArmOptions {
  std::string arm_id;                 // empty: the instance name
  std::optional<double> rate_factor;  // set: arm-sim owns the clock and publishes SimClock
};

class ArmNode {
 public:
  ArmNode(dds::ServiceNode& node, const runtime::Config& config, const ArmOptions& options);

 private:
  void tick();
  // Runs the control steps due at the clock (owned: its time at `monotonic_ns`); returns the
  // clock's time they ran up to.
  std::int64_t run_due_steps(std::int64_t monotonic_ns);
  void apply(const ArmEvents& events);
  [[nodiscard]] const dds::Reader<datethin_Trajectory>& subscribe_trajectories();

  dds::ServiceNode& node_;
  ArmSettings settings_;
  ArmLogic logic_;
  StepSchedule schedule_;
  std::optional<OwnedTimeline> owned_;
  std::int64_t last_sim_clock_wall_ns_ = 0;
  std::int64_t sim_clock_period_ns_;

  const dds::Writer<datethin_ArmState>& state_writer_;
  const dds::Writer<datethin_TaskOutcome>& outcome_writer_;
  const dds::Writer<datethin_SimClock>* clock_writer_ = nullptr;  // when owning the clock
  const dds::Reader<datethin_Trajectory>& trajectory_reader_;
};

}  // namespace datethin::armsim
