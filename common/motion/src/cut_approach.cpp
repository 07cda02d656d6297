#include "datethin/motion/cut_approach.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "datethin/motion/offline_plan.hpp"

namespace datethin::motion {

namespace {

// Quintic from (p0, v0, a0) to (p1, 0, 0) over duration_s: position, velocity and acceleration
// continuous at both ends (minimum jerk when v0 = a0 = 0).
class Quintic {
 public:
  Quintic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& a0,
          const Eigen::Vector3d& p1, double duration_s)
      : t_(duration_s) {
    const Eigen::Vector3d h = p1 - p0;
    const Eigen::Vector3d v = v0 * t_;  // in u = t / T
    const Eigen::Vector3d a = a0 * t_ * t_;
    c_[0] = p0;
    c_[1] = v;
    c_[2] = 0.5 * a;
    c_[3] = 10.0 * h - 6.0 * v - 1.5 * a;
    c_[4] = -15.0 * h + 8.0 * v + 1.5 * a;
    c_[5] = 6.0 * h - 3.0 * v - 0.5 * a;
  }

  // Position, velocity, acceleration at time t_s in [0, T].
  void at(double t_s, Waypoint& w) const {
    const double u = t_s / t_;
    Eigen::Vector3d p = c_[5], d = 5.0 * c_[5], dd = 20.0 * c_[5];
    for (int k = 4; k >= 0; --k) p = p * u + c_[k];
    for (int k = 4; k >= 1; --k) d = d * u + k * c_[k];
    for (int k = 4; k >= 2; --k) dd = dd * u + k * (k - 1) * c_[k];
    w.position_m = p;
    w.velocity_mps = d / t_;
    w.acceleration_mps2 = dd / (t_ * t_);
  }

 private:
  double t_;
  Eigen::Vector3d c_[6];
};

int steps_for(double duration_s, double dt_s) {
  return std::max(1, static_cast<int>(std::lround(duration_s / dt_s)));
}

// Appends `steps` waypoints of a quintic from the trajectory's last waypoint to p1 (at rest),
// the last one exactly on p1.
void append_quintic(Trajectory& t, const Eigen::Vector3d& p1, int steps) {
  const Waypoint from = t.waypoints.back();
  const double duration_s = steps * t.dt_s;
  const Quintic q(from.position_m, from.velocity_mps, from.acceleration_mps2, p1, duration_s);
  for (int k = 1; k <= steps; ++k) {
    Waypoint w = from;
    w.time_s = from.time_s + k * t.dt_s;
    q.at(k * t.dt_s, w);
    t.waypoints.push_back(w);
  }
  Waypoint& last = t.waypoints.back();
  last.position_m = p1;
  last.velocity_mps.setZero();
  last.acceleration_mps2.setZero();
}

void append_rest(Trajectory& t, int steps) {
  const Waypoint at = t.waypoints.back();
  for (int k = 1; k <= steps; ++k) {
    Waypoint w = at;
    w.time_s = at.time_s + k * t.dt_s;
    w.velocity_mps.setZero();
    w.acceleration_mps2.setZero();
    t.waypoints.push_back(w);
  }
}

}  // namespace

Eigen::Vector3d cut_side(const Eigen::Vector3d& cut_point_m, const Eigen::Vector3d& cut_direction,
                         const Eigen::Vector3d& side_reference_m) {
  const Eigen::Vector3d d = cut_direction.normalized();
  const Eigen::Vector3d to_ref = side_reference_m - cut_point_m;
  const Eigen::Vector3d normal = to_ref - to_ref.dot(d) * d;
  if (normal.norm() > 1e-6) return normal.normalized();
  const Eigen::Vector3d horizontal = d.cross(Eigen::Vector3d::UnitZ());
  if (horizontal.norm() > 1e-6) return horizontal.normalized();
  return d.cross(Eigen::Vector3d::UnitX()).normalized();
}

runtime::Result<CutPlan> plan_cut(const TdmpPlanner& planner, const CutRequest& r,
                                  const CutStroke& stroke,
                                  const std::optional<Workspace>& workspace,
                                  const std::optional<KeepOut>& keep_out) {
  using runtime::RefusalCode;
  const auto refuse = [](RefusalCode code, std::string reason) {
    return runtime::Refusal(runtime::Stage::motion, code, std::move(reason));
  };
  CutPlan plan;
  if (!r.cut_point_m.allFinite() || !r.cut_direction.allFinite() ||
      !r.side_reference_m.allFinite()) {
    return refuse(RefusalCode::invalid_input,
                  "cut point, cut direction or side reference is not finite");
  }
  if (r.cut_direction.norm() < 1e-9)
    return refuse(RefusalCode::invalid_input, "cut direction is zero");
  if (!(stroke.offset_m > 0.0) || !(stroke.stroke_s > 0.0) || !(stroke.retreat_s > 0.0) ||
      !(stroke.dwell_s >= 0.0)) {
    return refuse(RefusalCode::invalid_input,
                  "cut stroke needs offset_m, stroke_s, retreat_s > 0 and dwell_s >= 0");
  }
  plan.pre_cut_m = r.cut_point_m +
                   stroke.offset_m * cut_side(r.cut_point_m, r.cut_direction, r.side_reference_m);
  if (workspace) {
    if (const std::string why = workspace->check(r.cut_point_m); !why.empty())
      return refuse(RefusalCode::unreachable, "goal outside the workspace: " + why);
    if (const std::string why = workspace->check(plan.pre_cut_m); !why.empty())
      return refuse(RefusalCode::unreachable, "pre-cut point outside the workspace: " + why);
  }

  Trajectory& t = plan.trajectory;
  int stroke_steps = steps_for(stroke.stroke_s, r.dt_s);
  if (r.stroke_only) {
    if (!r.start_m.allFinite() || !r.start_velocity_mps.allFinite())
      return refuse(RefusalCode::invalid_input, "start or start velocity is not finite");
    if (!(r.tau_s > 0.0) || !(r.dt_s > 0.0) || !(r.dt_s <= r.tau_s) || !(r.settle_s >= 0.0)) {
      return refuse(RefusalCode::invalid_input,
                    "stroke re-plan needs tau_s > 0, dt_s in (0, tau_s] and settle_s >= 0");
    }
    t.dt_s = r.dt_s;
    t.tau_s = r.tau_s;
    t.start_m = r.start_m;
    Waypoint w;
    w.position_m = r.start_m;
    w.velocity_mps = r.start_velocity_mps;
    w.tool_orientation = r.tool_orientation.normalized();
    t.waypoints.push_back(w);
    stroke_steps = steps_for(r.tau_s, r.dt_s);
  } else {
    PlanRequest approach;
    approach.start_m = r.start_m;
    approach.start_velocity_mps = r.start_velocity_mps;
    approach.goal_m = plan.pre_cut_m;
    approach.tau_s = r.tau_s;
    approach.dt_s = r.dt_s;
    approach.tool_orientation = r.tool_orientation;
    approach.settle_s = 0.0;
    runtime::Result<Plan> tdmp = planner.plan(approach);
    if (!tdmp) return tdmp.refusal();
    plan.dmp = std::move(tdmp->dmp);
    t = std::move(tdmp->trajectory);
  }
  t.goal_m = r.cut_point_m;  // the trajectory's goal is the cut point: the keep-out exemption and
                             // cut_index use it
  plan.approach_end_s = t.waypoints.back().time_s;
  append_quintic(t, r.cut_point_m, stroke_steps);
  plan.stroke_end_s = t.waypoints.back().time_s;
  append_rest(t, stroke.dwell_s > 0.0 ? steps_for(stroke.dwell_s, r.dt_s) : 0);
  plan.cut_time_s = t.waypoints.back().time_s;
  append_quintic(t, plan.pre_cut_m, steps_for(stroke.retreat_s, r.dt_s));
  append_rest(t, static_cast<int>(std::lround(r.settle_s / r.dt_s)));

  if (auto unsafe = check_path(t, workspace, keep_out)) return *unsafe;
  return plan;
}

}  // namespace datethin::motion
