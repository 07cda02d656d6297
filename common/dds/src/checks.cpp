#include "datethin/dds/checks.hpp"

#include "datethin/dds/json.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace datethin::dds {

namespace {
runtime::Refusal invalid(std::string reason) {
  return {runtime::Stage::input, runtime::RefusalCode::invalid_input, std::move(reason)};
}
constexpr double kLargeCount = 1e9;  // fruit counts: any sane bunch is far below
}  // namespace

std::optional<runtime::Refusal> check_arm_state(const datethin_ArmState& s) {
  if (const auto field = find_non_finite(s)) return invalid(*field + " is not finite");
  const auto& q = s.tool_pose.orientation;
  const auto& p = s.tool_pose.position_m;
  const auto& u = s.tool_velocity_m_s;
  runtime::Validator v;
  v.unit_quaternion("tool_pose.orientation", q.w, q.x, q.y, q.z)
      .distance_at_most("tool_pose.position_m", p.x, p.y, p.z,
                        runtime::limits::kMaxDistanceFromBaseM)
      .in_range("tool_velocity_m_s speed", std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z), 0.0,
                runtime::limits::kMaxToolSpeedMps);
  known_enum(v, "mode", s.mode, "an ArmMode")
      .in_range("tracking_error_m", s.tracking_error_m, 0.0,
                runtime::limits::kMaxDistanceFromBaseM);
  return v.refusal();
}

std::optional<runtime::Refusal> check_task_outcome(const datethin_TaskOutcome& o) {
  runtime::Validator v;
  v.check(o.task_id != 0, "task_id is 0");
  known_enum(v, "status", o.status, "a TaskStatus");
  known_enum(v, "stage", o.stage, "a Stage");
  known_enum(v, "kind", o.kind, "a TaskKind");
  if (!v.ok()) return v.refusal();
  if (const auto field = find_non_finite(o)) return invalid(*field + " is not finite");
  const double big = std::numeric_limits<double>::max();
  v.in_range("duration_s", o.duration_s, 0.0, big)
      .in_range("movement_error_m", o.movement_error_m, 0.0, big)
      .in_range("tracking_error_max_m", o.tracking_error_max_m, 0.0, big)
      .in_range("fruits_left", static_cast<double>(o.fruits_left), -1.0, kLargeCount)
      .in_range("fruits_target", static_cast<double>(o.fruits_target), -1.0, kLargeCount);
  return v.refusal();
}

}  // namespace datethin::dds
