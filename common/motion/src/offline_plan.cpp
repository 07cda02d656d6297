#include "datethin/motion/offline_plan.hpp"

#include <exception>
#include <sstream>
#include <stdexcept>

namespace datethin::motion {

Eigen::Vector3d parse_vector3(const std::string& text) {
  std::stringstream ss(text);
  std::string cell;
  Eigen::Vector3d v;
  int i = 0;
  while (std::getline(ss, cell, ',')) {
    if (i >= 3) throw std::invalid_argument("expected x,y,z, got '" + text + "'");
    std::size_t used = 0;
    try {
      v[i] = std::stod(cell, &used);
    } catch (const std::exception&) {
      throw std::invalid_argument("not a number '" + cell + "' in '" + text + "'");
    }
    if (used != cell.size())
      throw std::invalid_argument("not a number '" + cell + "' in '" + text + "'");
    ++i;
  }
  if (i != 3 || !v.allFinite()) throw std::invalid_argument("expected x,y,z, got '" + text + "'");
  return v;
}

PlanResult plan_and_check(const TdmpPlanner& planner, const PlanRequest& request,
                          const std::optional<Workspace>& workspace,
                          const std::optional<KeepOut>& keep_out) {
  PlanResult result;
  if (workspace) {
    const std::string why = workspace->check(request.goal_m);
    if (!why.empty()) {
      result.reason = "goal outside the workspace: " + why;
      return result;
    }
  }
  result = planner.plan(request);
  if (!result.ok) return result;
  result.reason = check_path(result.trajectory, workspace, keep_out);
  result.ok = result.reason.empty();
  return result;
}

std::string check_path(const Trajectory& trajectory, const std::optional<Workspace>& workspace,
                       const std::optional<KeepOut>& keep_out) {
  if (workspace) {
    const std::string why = workspace->check_trajectory(trajectory);
    if (!why.empty()) return "path leaves the workspace: " + why;
  }
  if (keep_out) {
    if (const auto v = keep_out->first_violation(trajectory)) return v->reason();
  }
  return {};
}

PlanResult plan_offline(const OfflinePlanRequest& request) {
  PlanResult result;
  try {
    const TdmpPlanner planner(load_typical_trajectory(request.typical_path));
    PlanRequest r;
    r.start_m = request.start_m;
    r.goal_m = request.goal_m;
    r.tau_s = request.tau_s;
    r.dt_s = request.dt_s;
    result = plan_and_check(planner, r, request.workspace, request.keep_out);
    if (result.ok && !request.out_path.empty())
      write_trajectory_csv(request.out_path, result.trajectory);
  } catch (const std::exception& e) {
    result.ok = false;
    result.reason = e.what();
  }
  return result;
}

}  // namespace datethin::motion
