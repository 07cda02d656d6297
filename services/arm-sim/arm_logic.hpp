#pragma once
// arm-sim's logic without DDS: which Trajectory runs and which is refused, the queue bound, the
// quarantine of plans from before a restart, cancels, SafetyStop holds and emergency stops, the
// truths a cut is scored against, and one control step of the arm. Every call says what the node
// is to publish (ArmEvents); time comes in as an argument, so tests need no clock. ArmNode keeps
// the control schedule and the clock it may own.

#include "arm_parts.hpp"

#include "datethin.h"
#include "datethin/dds/input_refusal.hpp"
#include "datethin/motion/safety.hpp"
#include "datethin/robot/arm_follower.hpp"
#include "datethin/robot/throw_sim.hpp"
#include "datethin/runtime/config.hpp"
#include "datethin/runtime/log.hpp"
#include "datethin/runtime/task_book.hpp"
#include "datethin/runtime/validate.hpp"

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace datethin::armsim {

[[nodiscard]] runtime::ConfigSchema config_schema();

// The config keys of config_schema() in one struct.
struct ArmSettings {
  robot::FollowerConfig follower;  // control period, goal tolerance, settle and silence timeouts
  int max_catch_up_steps = 50;
  double sim_clock_period_ms = 20.0;
  std::size_t max_queued_tasks = 8;
  double max_trajectory_s = 120.0;
  std::size_t max_truth_fruitlets = 50000;
};
[[nodiscard]] ArmSettings arm_settings(const runtime::Config& config);

// How long a plan from before a restart waits for the planner's dispose before it ends FAILED.
inline constexpr auto kRestartQuarantineNs =
    static_cast<std::int64_t>(runtime::limits::kRestartQuarantineS * 1e9);
static_assert(runtime::limits::kRestartQuarantineS > runtime::limits::kMaxDisposeGraceS,
              "a plan from before a restart must outwait the planner's dispose");

// BunchTruths kept for scoring (the oldest bunch is forgotten first).
inline constexpr std::size_t kTruthCapacity = 1024;

using runtime::LogLine;

// What one call asks the node to do: publish `outcomes` and `arm_state`, refuse `rejections`,
// count `counters` once each, report `errors` (last_error without a rejection), log `log`, and
// set the service state when `service_state` is set.
struct ArmEvents {
  std::vector<datethin_TaskOutcome> outcomes{};
  std::vector<dds::InputRefusal> rejections{};
  std::vector<std::string> counters{};
  std::vector<std::string> errors{};
  std::vector<LogLine> log{};
  std::optional<datethin_ServiceState> service_state{};
  std::optional<datethin_ArmState> arm_state{};
};

class ArmLogic {
 public:
  // `started_wall_ns`: when this arm started; a Trajectory stamped earlier was planned before a
  // restart. `ik_seed` seeds the reachability check's IK restarts.
  ArmLogic(const ArmSettings& settings, std::string arm_id, std::int64_t started_wall_ns,
           std::uint64_t ik_seed = 20260101);

  // `monotonic_ns` starts the restart quarantine of a plan from before a restart.
  ArmEvents on_trajectory(const datethin_Trajectory& t, std::int64_t monotonic_ns);
  // The planner disposed a task's Trajectory: a quarantined plan of it ended before the restart.
  ArmEvents on_trajectory_disposed(std::uint64_t task_id);
  ArmEvents on_cancel(const datethin_TaskCancel& c);
  ArmEvents on_safety(const datethin_SafetyStop& s);
  ArmEvents on_truth(const datethin_BunchTruth& truth);
  // Ends FAILED the quarantined plans whose wait has passed at `monotonic_ns`.
  ArmEvents end_quarantined(std::int64_t monotonic_ns);
  // One control period at `now_ns` (the clock the arm runs on). `source_matched`: a Trajectory
  // writer is matched (the silent-source hold).
  ArmEvents control_step(std::int64_t now_ns, bool source_matched);

  [[nodiscard]] const std::string& arm_id() const { return arm_id_; }
  [[nodiscard]] double control_period_s() const { return settings_.follower.control_period_s; }
  [[nodiscard]] robot::ArmStatus status() const { return follower_.status(); }
  [[nodiscard]] std::size_t quarantined() const { return quarantined_.size(); }
  [[nodiscard]] std::size_t truths() const { return truths_.size(); }

 private:
  // A plan from before a restart, held until its quarantine ends.
  struct Quarantined {
    TaskInfo info;
    std::int64_t fail_at_monotonic_ns = 0;
    std::string reason;
  };

  // Why a trajectory planned before this arm started must not run (nullopt: it was not): after a
  // restart the arm is at home, not where the old plan left it (docs/services.md, Faults).
  [[nodiscard]] std::optional<runtime::Refusal> planned_before_restart(
      const datethin_Trajectory& t, const motion::Trajectory& m) const;
  // The checks of a trajectory that passed the revision verdict; false when it was refused.
  bool admit(const datethin_Trajectory& t, const TaskInfo& info, bool is_new, ArmEvents& events);
  void refuse_unreachable(const datethin_Trajectory& t, const TaskInfo& info, bool is_new,
                          const std::string& reason, ArmEvents& events);
  void submit(const datethin_Trajectory& t, TaskInfo info, motion::Trajectory trajectory,
              bool is_new, ArmEvents& events);
  void apply_safety(ArmEvents& events);
  [[nodiscard]] datethin_ServiceState service_state() const;
  void track_release(const std::optional<robot::TaskResult>& result,
                     const robot::ArmStatus& status);
  [[nodiscard]] datethin_ArmState arm_state(const robot::ArmStatus& status) const;
  // Outcome of a task the follower ended (done, failed, cancelled).
  void publish_result(const robot::TaskResult& result, ArmEvents& events,
                      std::optional<datethin_TaskStatus> status_override = {});
  void score(const robot::TaskResult& r, const TaskInfo& info, datethin_TaskOutcome& o) const;
  // Outcome of a task that ends without running (cancelled in the queue, refused on arrival).
  void publish_unrun(const TaskInfo& info, datethin_TaskStatus status, const std::string& reason,
                     ArmEvents& events);
  // The arm's outcome of `info` before its run's figures: not scored (fruits -1).
  [[nodiscard]] datethin_TaskOutcome outcome_of(const TaskInfo& info, std::uint32_t revision,
                                                datethin_TaskStatus status,
                                                std::string_view reason) const;
  // Ends the task in the book: take `o` apart from any TaskInfo that lives there.
  void send_outcome(const datethin_TaskOutcome& o, ArmEvents& events);

  ArmSettings settings_;
  std::string arm_id_;
  std::int64_t started_wall_ns_;
  robot::ArmFollower follower_;
  motion::Workspace reach_;
  TaskBook book_;
  std::map<std::uint64_t, Quarantined> quarantined_;
  SafetyLatch latch_;
  bool estopped_ = false;
  bool silent_ = false;
  std::map<std::uint64_t, TruthSummary> truths_;  // by bunch_id, bounded (oldest dropped)
  std::deque<std::uint64_t> truth_order_;
  std::mt19937_64 ik_rng_;
  // Per-step state of the running task (throwing: the release at peak tool speed).
  Eigen::Vector3d last_tool_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tool_velocity_mps_ = Eigen::Vector3d::Zero();
  std::uint64_t tracked_task_ = 0;
  double tracked_time_s_ = 0.0;
  robot::ReleaseTracker release_;
};

}  // namespace datethin::armsim
