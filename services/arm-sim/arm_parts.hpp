#pragma once
// The parts of arm-sim's logic, without DDS: what is remembered of each task until its outcome,
// the SafetyStop latch over all sources, the fixed-rate control schedule, the simulated clock
// arm-sim owns with --rate-factor, the thinning truth it scores against and the flight model of a
// throw. ArmLogic (arm_logic.hpp) composes them; ArmNode runs the schedule and the clock.

#include "datethin.h"
#include "datethin/robot/cut_score.hpp"
#include "datethin/robot/flight.hpp"
#include "datethin/runtime/task_book.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace datethin::armsim {

// What the arm keeps of a task from its Trajectory until the task's outcome is published.
struct TaskInfo {
  std::uint64_t task_id = 0;
  std::uint32_t revision = 0;
  datethin_TaskKind kind = datethin_TASK_THINNING;
  std::uint64_t bunch_id = 0;
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  double remaining_length_cm = 0.0;
  double planned_peak_speed_time_s = 0.0;  // throwing: release time on the planned trajectory
  datethin_FlightModel flight_model = datethin_FLIGHT_BALLISTIC;
  double throw_angle_deg = 0.0;  // throwing: beta and R, which the adapted flight model needs
  double throw_radius_m = 0.0;
  std::int64_t capture_time_ns = 0;
};

// What the arm remembers of its tasks: the open ones in arrival order (the queue order) with their
// TaskInfo, the ended ones (refused afterwards: transient-local re-delivery must not run a task
// twice) and those cancelled before their Trajectory arrived (they end as cancelled on arrival).
using TaskBook = runtime::TaskBook<std::uint32_t, TaskInfo>;

// Opens or revises the task of `info` (a newer revision keeps the task's place).
void track(TaskBook& book, const TaskInfo& info);

// SafetyStop is keyed by source: the arm holds while any source's latest command is HOLD, and is
// emergency-stopped while any source's latest command is EMERGENCY_STOP (that source's RESUME
// clears it). A source that disappears keeps its last command: silence is not consent.
class SafetyLatch {
 public:
  // `wall_time_ns`: the command's header.wall_time_ns (0: not stamped).
  void apply(const std::string& source, datethin_SafetyCommand command, const std::string& reason,
             std::int64_t wall_time_ns = 0);
  // Wall time of `source`'s command in force (0: none, or not stamped).
  [[nodiscard]] std::int64_t wall_time_ns(const std::string& source) const;
  [[nodiscard]] bool holding() const;
  [[nodiscard]] bool emergency() const;
  // "source: reason" of the first source that holds or stops (empty when none).
  [[nodiscard]] std::string why() const;

 private:
  struct Entry {
    datethin_SafetyCommand command;
    std::string reason;
    std::int64_t wall_time_ns = 0;
  };
  std::map<std::string, Entry> by_source_;
};

// Fixed-period control steps on a clock: how many are due now. More than `max_steps_per_tick`
// due at once means the loop fell behind; the excess is skipped (counted) so the arm never races.
class StepSchedule {
 public:
  StepSchedule(std::int64_t period_ns, int max_steps_per_tick);
  void start(std::int64_t now_ns) {
    next_ns_ = now_ns;
    started_ = true;
  }
  // Steps due at `now_ns`; the caller runs them at next_ns(), advancing with advance().
  [[nodiscard]] int due(std::int64_t now_ns);
  [[nodiscard]] std::int64_t next_ns() const { return next_ns_; }
  void advance() { next_ns_ += period_ns_; }
  [[nodiscard]] std::int64_t period_ns() const { return period_ns_; }
  [[nodiscard]] std::uint64_t skipped() const { return skipped_; }
  // Steps skipped by the last due() (the owned clock slips by them instead of jumping).
  [[nodiscard]] int last_skipped() const { return last_skipped_; }

 private:
  std::int64_t period_ns_;
  int max_steps_;
  std::int64_t next_ns_ = 0;
  bool started_ = false;
  std::uint64_t skipped_ = 0;
  int last_skipped_ = 0;
};

// The simulated clock arm-sim owns with --rate-factor: sim = start + rate * (monotonic - anchor).
// When the control loop falls behind, the clock slips (runs slower) instead of jumping, so
// simulated time and the arm's motion stay in step.
class OwnedTimeline {
 public:
  OwnedTimeline(std::int64_t sim_start_ns, std::int64_t monotonic_start_ns, double rate_factor);
  [[nodiscard]] std::int64_t sim_at(std::int64_t monotonic_ns) const;
  void slip(std::int64_t sim_ns);
  [[nodiscard]] double rate_factor() const { return rate_factor_; }

 private:
  std::int64_t sim_start_ns_;
  double anchor_monotonic_ns_;
  double rate_factor_;
};

// The part of a BunchTruth the cut is scored against (sway ignored: phase-0 positions).
struct TruthSummary {
  Eigen::Vector3d bundling_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d hanging_direction =
      -Eigen::Vector3d::UnitZ();  // bunch frame -z in the base frame
  double true_remaining_length_cm = 0.0;
  int target_fruits_left = 0;
  std::vector<Eigen::Vector3d> bottom_cluster_fruitlets_m;
  std::int64_t source_time_ns =
      0;  // header.source_time_ns: a later truth of the bunch must be newer
};
TruthSummary summarize(const datethin_BunchTruth& truth);

// The cut geometry for scoring: the cut direction is from the true bundling point to the planned
// goal (the plane the planner aimed at); the bunch's hanging direction when the goal sits on it.
robot::CutGeometry cut_geometry(const TruthSummary& truth, const Eigen::Vector3d& goal_m);

// The flight model a Trajectory asks for (an unknown raw value: ballistic).
robot::FlightModel flight_model(const datethin_FlightModel& model);

// Landing of a throw released in `release` under the task's flight model (robot::land).
std::optional<robot::Landing> throw_landing(const TaskInfo& task,
                                            const robot::ReleaseState& release);

}  // namespace datethin::armsim
