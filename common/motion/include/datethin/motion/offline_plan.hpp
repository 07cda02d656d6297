#pragma once
// The library side of `tdmp-planner plan --typical FILE --start x,y,z --goal x,y,z --tau S --dt S
// --out F`.

#include <Eigen/Core>

#include <optional>
#include <string>

#include "datethin/motion/safety.hpp"
#include "datethin/motion/tdmp.hpp"
#include "datethin/runtime/refusal.hpp"

namespace datethin::motion {

struct OfflinePlanRequest {
  std::string typical_path;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  double tau_s = 1.0;
  double dt_s = 0.01;
  std::string out_path;                ///< empty: do not write
  std::optional<Workspace> workspace;  ///< checked when set
  std::optional<KeepOut> keep_out;     ///< checked when set
};

/// Plans, then applies the checks the planner service must apply: goal inside the workspace before
/// planning, every waypoint inside it after, and no waypoint in the keep-out volume. The refusal
/// otherwise.
runtime::Result<Plan> plan_and_check(const TdmpPlanner& planner, const PlanRequest& request,
                                     const std::optional<Workspace>& workspace,
                                     const std::optional<KeepOut>& keep_out);

/// The checks on a planned path: every waypoint inside the workspace ("path leaves the workspace:
/// ..."), none in the keep-out volume. nullopt when the path passes, else the refusal
/// (unsafe_path).
std::optional<runtime::Refusal> check_path(const Trajectory& trajectory,
                                           const std::optional<Workspace>& workspace,
                                           const std::optional<KeepOut>& keep_out);

/// Loads, plans, checks and writes. Never throws for bad input: the refusal names the problem.
runtime::Result<Plan> plan_offline(const OfflinePlanRequest& request);

/// Parses "x,y,z" (metres). Throws std::invalid_argument with the text on failure.
Eigen::Vector3d parse_vector3(const std::string& text);

}  // namespace datethin::motion
