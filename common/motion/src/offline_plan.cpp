#include "datethin/motion/offline_plan.hpp"

#include <exception>
#include <sstream>
#include <stdexcept>
#include <utility>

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

runtime::Result<Plan> plan_and_check(const TdmpPlanner& planner, const PlanRequest& request,
                                     const std::optional<Workspace>& workspace,
                                     const std::optional<KeepOut>& keep_out) {
  if (workspace) {
    const std::string why = workspace->check(request.goal_m);
    if (!why.empty()) {
      return runtime::Refusal(runtime::Stage::motion, runtime::RefusalCode::unreachable,
                              "goal outside the workspace: " + why);
    }
  }
  runtime::Result<Plan> result = planner.plan(request);
  if (!result) return result;
  if (auto refused = check_path(result->trajectory, workspace, keep_out)) return *refused;
  return result;
}

std::optional<runtime::Refusal> check_path(const Trajectory& trajectory,
                                           const std::optional<Workspace>& workspace,
                                           const std::optional<KeepOut>& keep_out) {
  const auto unsafe = [](std::string reason) {
    return runtime::Refusal(runtime::Stage::motion, runtime::RefusalCode::unsafe_path,
                            std::move(reason));
  };
  if (workspace) {
    const std::string why = workspace->check_trajectory(trajectory);
    if (!why.empty()) return unsafe("path leaves the workspace: " + why);
  }
  if (keep_out) {
    if (const auto v = keep_out->first_violation(trajectory)) return unsafe(v->reason());
  }
  return std::nullopt;
}

runtime::Result<Plan> plan_offline(const OfflinePlanRequest& request) {
  try {
    const TdmpPlanner planner(load_typical_trajectory(request.typical_path));
    PlanRequest r;
    r.start_m = request.start_m;
    r.goal_m = request.goal_m;
    r.tau_s = request.tau_s;
    r.dt_s = request.dt_s;
    runtime::Result<Plan> result = plan_and_check(planner, r, request.workspace, request.keep_out);
    if (result && !request.out_path.empty())
      write_trajectory_csv(request.out_path, result->trajectory);
    return result;
  } catch (const std::exception& e) {
    // The typical trajectory could not be read, or the plan not written.
    return runtime::Refusal(runtime::Stage::motion, runtime::RefusalCode::invalid_input, e.what());
  }
}

}  // namespace datethin::motion
