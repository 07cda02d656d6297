#include "datethin/motion/tdmp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "datethin/motion/similarity.hpp"

namespace datethin::motion {

namespace {
bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}
runtime::Refusal refused(runtime::RefusalCode code, std::string reason) {
  return {runtime::Stage::motion, code, std::move(reason)};
}
}  // namespace

TdmpPlanner::TdmpPlanner(TypicalTrajectory typical, DmpConfig config, std::size_t fit_samples)
    : typical_(std::move(typical)), config_(config) {
  if (typical_.size() < 3)
    throw std::invalid_argument("TdmpPlanner: typical trajectory needs >= 3 samples");
  if (fit_samples != 0 || !typical_.is_uniform()) {
    typical_ = typical_.resampled_uniform(fit_samples != 0 ? fit_samples : typical_.size());
  }
  demo_dt_s_ = typical_.duration_s() / static_cast<double>(typical_.size() - 1);
}

std::vector<Eigen::Vector3d> TdmpPlanner::transformed_path(const Eigen::Vector3d& start_m,
                                                           const Eigen::Vector3d& goal_m) const {
  const Similarity sim = similarity_for(typical_.start(), typical_.goal(), start_m, goal_m);
  std::vector<Eigen::Vector3d> out;
  out.reserve(typical_.size());
  const bool demo_degenerate = (typical_.goal() - typical_.start()).norm() < kMinDisplacementM;
  const double duration = typical_.duration_s();
  for (std::size_t k = 0; k < typical_.size(); ++k) {
    Eigen::Vector3d p = sim.apply(typical_.position_m[k]);
    // A closed demo (start == goal) has no direction to rotate: it is translated, and the new
    // start->goal offset is added as a linear ramp in time so the path still ends on the goal.
    if (demo_degenerate) p += (typical_.time_s[k] / duration) * (goal_m - start_m);
    out.push_back(p);
  }
  out.back() = goal_m;  // exact, not a rounding of s R (g - y0)
  return out;
}

runtime::Result<Plan> TdmpPlanner::plan(const PlanRequest& r) const {
  using runtime::RefusalCode;
  if (!finite(r.start_m) || !finite(r.goal_m) || !finite(r.start_velocity_mps))
    return refused(RefusalCode::invalid_input, "start, goal or start velocity is not finite");
  if (!(r.tau_s > 0.0) || !std::isfinite(r.tau_s))
    return refused(RefusalCode::invalid_input, "tau_s must be > 0");
  if (!(r.dt_s > 0.0) || !(r.dt_s <= r.tau_s))
    return refused(RefusalCode::invalid_input, "dt_s must be in (0, tau_s]");
  if (!(r.settle_s >= 0.0)) return refused(RefusalCode::invalid_input, "settle_s must be >= 0");
  Plan result;
  const std::vector<Eigen::Vector3d> path = transformed_path(r.start_m, r.goal_m);
  // Fit on the demo's own grid; the fitted tau equals the demo duration, rollout tau is the
  // request's.
  result.dmp = Dmp::fit(config_, path, demo_dt_s_);
  const int n_steps = static_cast<int>(std::lround((r.tau_s + r.settle_s) / r.dt_s));
  // Integrate at (about) the fit's normalised step dt/tau, so the rollout inherits the fit's
  // integrator consistency; output every `substeps` internal steps.
  const double fit_step = r.tau_s * demo_dt_s_ / typical_.duration_s();
  const int substeps = std::max(1, static_cast<int>(std::lround(r.dt_s / fit_step)));
  const double h = r.dt_s / substeps;
  Trajectory& t = result.trajectory;
  t.dt_s = r.dt_s;
  t.tau_s = r.tau_s;
  t.start_m = r.start_m;
  t.goal_m = r.goal_m;
  t.dmp_config = config_;
  t.waypoints.reserve(static_cast<std::size_t>(n_steps) + 1);
  const Eigen::Quaterniond q = r.tool_orientation.normalized();
  DmpRunner runner(result.dmp, r.start_m, r.goal_m, r.tau_s, r.start_velocity_mps);
  for (int k = 0; k <= n_steps; ++k) {
    if (k > 0) {
      for (int s = 0; s < substeps; ++s) runner.step(h);
    }
    Waypoint w;
    w.time_s = static_cast<double>(k) * r.dt_s;
    w.position_m = runner.state().position_m;
    w.velocity_mps = runner.state().velocity_mps;
    w.acceleration_mps2 = runner.state().acceleration_mps2;
    w.tool_orientation = q;
    if (!w.position_m.allFinite())
      return refused(RefusalCode::plan_failed, "rollout produced a non-finite position");
    t.waypoints.push_back(w);
  }
  if (t.waypoints.size() > 1)
    t.waypoints.front().acceleration_mps2 = t.waypoints[1].acceleration_mps2;
  return result;
}

runtime::Result<Plan> TdmpPlanner::replan(const Eigen::Vector3d& current_position_m,
                                          const Eigen::Vector3d& current_velocity_mps,
                                          const Eigen::Vector3d& new_goal_m, double tau_s,
                                          double dt_s,
                                          const Eigen::Quaterniond& tool_orientation) const {
  PlanRequest r;
  r.start_m = current_position_m;
  r.start_velocity_mps = current_velocity_mps;
  r.goal_m = new_goal_m;
  r.tau_s = tau_s;
  r.dt_s = dt_s;
  r.tool_orientation = tool_orientation;
  return plan(r);
}

}  // namespace datethin::motion
