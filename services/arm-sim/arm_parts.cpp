#include "arm_parts.hpp"

#include "datethin/dds/geometry.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace datethin::armsim {

// ---- TaskBook ---------------------------------------------------------------------------------

void track(TaskBook& book, const TaskInfo& info) {
  book.record(info.task_id, info.revision) = info;
}

// ---- SafetyLatch ------------------------------------------------------------------------------

void SafetyLatch::apply(const std::string& source, datethin_SafetyCommand command,
                        const std::string& reason, std::int64_t wall_time_ns) {
  by_source_.insert_or_assign(source, Entry{command, reason, wall_time_ns});
}

std::int64_t SafetyLatch::wall_time_ns(const std::string& source) const {
  const auto it = by_source_.find(source);
  return it == by_source_.end() ? 0 : it->second.wall_time_ns;
}

bool SafetyLatch::holding() const {
  return std::any_of(by_source_.begin(), by_source_.end(),
                     [](const auto& e) { return e.second.command == datethin_SAFETY_HOLD; });
}

bool SafetyLatch::emergency() const {
  return std::any_of(by_source_.begin(), by_source_.end(), [](const auto& e) {
    return e.second.command == datethin_SAFETY_EMERGENCY_STOP;
  });
}

std::string SafetyLatch::why() const {
  for (const auto& [source, e] : by_source_) {
    if (e.command == datethin_SAFETY_EMERGENCY_STOP) return source + ": " + e.reason;
  }
  for (const auto& [source, e] : by_source_) {
    if (e.command == datethin_SAFETY_HOLD) return source + ": " + e.reason;
  }
  return {};
}

// ---- StepSchedule -----------------------------------------------------------------------------

StepSchedule::StepSchedule(std::int64_t period_ns, int max_steps_per_tick)
    : period_ns_(std::max<std::int64_t>(1, period_ns)),
      max_steps_(std::max(1, max_steps_per_tick)) {}

int StepSchedule::due(std::int64_t now_ns) {
  last_skipped_ = 0;
  if (!started_) start(now_ns);
  if (now_ns < next_ns_) return 0;
  const std::int64_t n = (now_ns - next_ns_) / period_ns_ + 1;
  if (n > max_steps_) {
    last_skipped_ = static_cast<int>(std::min<std::int64_t>(n - max_steps_, 1 << 30));
    skipped_ += static_cast<std::uint64_t>(n - max_steps_);
    next_ns_ += (n - max_steps_) * period_ns_;
    return max_steps_;
  }
  return static_cast<int>(n);
}

// ---- OwnedTimeline ----------------------------------------------------------------------------

OwnedTimeline::OwnedTimeline(std::int64_t sim_start_ns, std::int64_t monotonic_start_ns,
                             double rate_factor)
    : sim_start_ns_(sim_start_ns),
      anchor_monotonic_ns_(static_cast<double>(monotonic_start_ns)),
      rate_factor_(rate_factor) {}

std::int64_t OwnedTimeline::sim_at(std::int64_t monotonic_ns) const {
  return sim_start_ns_ +
         static_cast<std::int64_t>((static_cast<double>(monotonic_ns) - anchor_monotonic_ns_) *
                                   rate_factor_);
}

void OwnedTimeline::slip(std::int64_t sim_ns) {
  // Later anchor = less simulated time has passed: the clock gives up `sim_ns` it could not use.
  anchor_monotonic_ns_ += static_cast<double>(sim_ns) / rate_factor_;
}

// ---- Truth and scoring ------------------------------------------------------------------------

TruthSummary summarize(const datethin_BunchTruth& truth) {
  TruthSummary s;
  s.bundling_point_m = dds::to_eigen(truth.bundling_point_m);
  const Eigen::Quaterniond rotation = dds::to_eigen(truth.bunch_pose.orientation);
  if (rotation.norm() > 1e-9)
    s.hanging_direction = -(rotation.normalized() * Eigen::Vector3d::UnitZ());
  s.true_remaining_length_cm = truth.remaining_length_cm;
  s.source_time_ns = truth.header.source_time_ns;
  s.target_fruits_left = static_cast<int>(truth.target_fruits_left);
  for (std::uint32_t i = 0; i < truth.spikelets._length; ++i) {
    const datethin_Spikelet& sp = truth.spikelets._buffer[i];
    if (sp.cluster != 0) continue;  // only the bottom cluster stays after thinning
    for (std::uint32_t k = 0; k < sp.fruitlets._length; ++k) {
      s.bottom_cluster_fruitlets_m.push_back(dds::to_eigen(sp.fruitlets._buffer[k].center_m));
    }
  }
  return s;
}

robot::CutGeometry cut_geometry(const TruthSummary& truth, const Eigen::Vector3d& goal_m) {
  robot::CutGeometry g;
  g.bundling_point_m = truth.bundling_point_m;
  const Eigen::Vector3d towards_goal = goal_m - truth.bundling_point_m;
  g.cut_direction = towards_goal.norm() > 1e-3 ? Eigen::Vector3d(towards_goal.normalized())
                                               : truth.hanging_direction;
  g.true_remaining_length_m = truth.true_remaining_length_cm * 0.01;
  g.bottom_cluster_fruitlets_m = truth.bottom_cluster_fruitlets_m;
  g.target_fruitlets_left = truth.target_fruits_left;
  return g;
}

robot::FlightModel flight_model(const datethin_FlightModel& model) {
  // Read as the raw 32-bit value: an out-of-range enum from the wire is not UB here.
  std::uint32_t raw = 0;
  static_assert(sizeof raw == sizeof model);
  std::memcpy(&raw, &model, sizeof raw);
  return raw == static_cast<std::uint32_t>(datethin_FLIGHT_ADAPTED) ? robot::FlightModel::adapted
                                                                    : robot::FlightModel::ballistic;
}

std::optional<robot::Landing> throw_landing(const TaskInfo& task,
                                            const robot::ReleaseState& release) {
  return robot::land(flight_model(task.flight_model), release, task.throw_angle_deg,
                     task.throw_radius_m);
}

}  // namespace datethin::armsim
