#include "arm_checks.hpp"

#include "datethin/dds/checks.hpp"
#include "datethin/dds/geometry.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/task_book.hpp"
#include "datethin/runtime/validate.hpp"

#include <fmt/format.h>
#include <limits>
#include <utility>

namespace datethin::armsim {

namespace {
constexpr double kMinFruitletRadiusM = 1e-4;
constexpr double kMaxFruitletRadiusM = 0.1;  // a date fruitlet is about a centimetre

runtime::Refusal invalid_field(std::string reason) {
  return {runtime::Stage::arm, runtime::RefusalCode::invalid_input, std::move(reason)};
}
runtime::Refusal out_of_reach(std::string reason) {
  return {runtime::Stage::arm, runtime::RefusalCode::unreachable, std::move(reason)};
}

// The ids, enums, numbers and waypoint timing of a Trajectory (nullopt when they are sound).
std::optional<runtime::Refusal> check_trajectory_fields(const datethin_Trajectory& t) {
  if (runtime::is_reserved_task_id(t.task_id))
    return runtime::reserved_task_id_refusal(runtime::Stage::arm);
  // Raw values first: an out-of-range enum from the wire must not be loaded as the enum type.
  if (const auto kind = dds::enum_raw(t.kind);
      kind != datethin_TASK_THINNING && kind != datethin_TASK_THROWING) {
    return invalid_field("unknown task kind " + std::to_string(kind));
  }
  runtime::Validator v(runtime::Stage::arm);
  if (!dds::known_enum(v, "flight_model", t.flight_model, "a FlightModel").ok()) return v.refusal();
  if (const auto field = dds::find_non_finite(t))
    return invalid_field("non-finite value in " + *field);
  if (!v.positive("dt_s", t.dt_s).ok()) return v.refusal();
  const auto waypoints = dds::view(t.waypoints);
  if (waypoints.empty()) return invalid_field("no waypoints");
  if (waypoints.front().t_s < 0.0) return invalid_field("first waypoint before t = 0");
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    if (!(waypoints[i].t_s > waypoints[i - 1].t_s)) {
      return invalid_field("waypoint times not increasing at index " + std::to_string(i));
    }
  }
  return std::nullopt;
}
}  // namespace

motion::Workspace hp6_reach() {
  // 0.15 + 0.57 + |(0.155, 0.635)| + 0.095 m about the shoulder.
  motion::Workspace w;
  w.min_radius_m = 0.0;
  w.max_radius_m = 1.47;
  w.min_height_m = -std::numeric_limits<double>::max();
  w.max_height_m = std::numeric_limits<double>::max();
  return w;
}

std::optional<runtime::Refusal> check_trajectory(const datethin_Trajectory& t,
                                                 double max_duration_s,
                                                 const motion::Workspace& reach) {
  if (auto refused_fields = check_trajectory_fields(t)) return refused_fields;
  const auto waypoints = dds::view(t.waypoints);
  if (waypoints.back().t_s > max_duration_s) {
    return invalid_field(
        fmt::format("the motion lasts {:.1f} s, longer than max_trajectory_s {:.1f} s",
                    waypoints.back().t_s, max_duration_s));
  }
  runtime::Validator v(runtime::Stage::arm);
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const auto& q = waypoints[i].tool_orientation;
    if (!v.unit_quaternion("waypoints[" + std::to_string(i) + "].tool_orientation", q.w, q.x, q.y,
                           q.z)
             .ok()) {
      return v.refusal();
    }
  }
  if (const std::string why = reach.check(dds::to_eigen(t.goal_m)); !why.empty())
    return out_of_reach("goal outside the workspace: " + why);
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (const std::string why = reach.check(dds::to_eigen(waypoints[i].position_m)); !why.empty()) {
      return out_of_reach("waypoint " + std::to_string(i) + ": " + why);
    }
  }
  return std::nullopt;
}

std::optional<runtime::Refusal> check_truth(const datethin_BunchTruth& t,
                                            std::size_t max_fruitlets) {
  runtime::Validator v(runtime::Stage::arm);
  v.check(t.bunch_id != 0, "bunch_id 0 is reserved (0: bunch unknown)");
  dds::known_enum(v, "whorl", t.whorl, "a Whorl");
  dds::known_enum(v, "epoch", t.epoch, "an Epoch");
  if (!v.ok()) return v.refusal();
  if (const auto field = dds::find_non_finite(t))
    return invalid_field("non-finite value in " + *field);
  const auto& b = t.bundling_point_m;
  const auto& q = t.bunch_pose.orientation;
  v.in_range("remaining_length_cm", t.remaining_length_cm, 0.0,
             runtime::limits::kMaxRemainingLengthCm)
      .distance_at_most("bundling_point_m", b.x, b.y, b.z, runtime::limits::kMaxDistanceFromBaseM)
      .unit_quaternion("bunch_pose.orientation", q.w, q.x, q.y, q.z)
      .in_range("sway.amplitude_deg", t.sway.amplitude_deg, 0.0, 90.0);
  if (t.sway.amplitude_deg > 0.0) v.positive("sway.period_s", t.sway.period_s);
  std::size_t fruitlets = 0;
  const auto spikelets = dds::view(t.spikelets);
  for (std::size_t i = 0; i < spikelets.size() && v.ok(); ++i) {
    const std::string at = "spikelets[" + std::to_string(i) + "]";
    v.check(spikelets[i].cluster <= 2,
            at + ".cluster " + std::to_string(spikelets[i].cluster) + " is not 0, 1 or 2");
    const auto fs = dds::view(spikelets[i].fruitlets);
    for (std::size_t k = 0; k < fs.size() && v.ok(); ++k) {
      v.in_range(at + ".fruitlets[" + std::to_string(k) + "].radius_m", fs[k].radius_m,
                 kMinFruitletRadiusM, kMaxFruitletRadiusM);
    }
    fruitlets += fs.size();
  }
  if (!v.ok()) return v.refusal();
  if (fruitlets > max_fruitlets) {
    return invalid_field(std::to_string(fruitlets) + " fruitlets, at most " +
                         std::to_string(max_fruitlets) + " (max_truth_fruitlets)");
  }
  return std::nullopt;
}

motion::Trajectory to_motion(const datethin_Trajectory& t) {
  motion::Trajectory m;
  m.dt_s = t.dt_s;
  m.tau_s = t.dmp.tau_s;
  m.goal_m = dds::to_eigen(t.goal_m);
  const auto waypoints = dds::view(t.waypoints);
  m.waypoints.reserve(waypoints.size());
  for (const datethin_Waypoint& w : waypoints) {
    motion::Waypoint o;
    o.time_s = w.t_s;
    o.position_m = dds::to_eigen(w.position_m);
    o.velocity_mps = dds::to_eigen(w.velocity_m_s);
    o.acceleration_mps2 = dds::to_eigen(w.acceleration_m_s2);
    const Eigen::Quaterniond q = dds::to_eigen(w.tool_orientation);
    o.tool_orientation = q.norm() > 1e-9 ? q.normalized() : Eigen::Quaterniond::Identity();
    m.waypoints.push_back(o);
  }
  m.start_m = m.waypoints.front().position_m;
  return m;
}

}  // namespace datethin::armsim
