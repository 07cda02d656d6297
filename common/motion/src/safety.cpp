#include "datethin/motion/safety.hpp"

#include <algorithm>
#include <cstdio>

namespace datethin::motion {

double Capsule::distance(const Eigen::Vector3d& p_m) const noexcept {
  const Eigen::Vector3d ab = b_m - a_m;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p_m - a_m).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p_m - (a_m + u * ab)).norm() - radius_m;
}

std::string KeepOutViolation::reason() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "path enters keep-out volume '%s' at waypoint %zu (t = %.3f s, depth %.3f m)",
                volume.c_str(), waypoint_index, time_s, depth_m);
  return buf;
}

std::optional<KeepOutViolation> KeepOut::first_violation(const Trajectory& trajectory) const {
  for (std::size_t i = 0; i < trajectory.waypoints.size(); ++i) {
    const Waypoint& w = trajectory.waypoints[i];
    if ((w.position_m - trajectory.goal_m).norm() <= goal_clearance_m) continue;
    for (const Capsule& c : volumes) {
      const double d = c.distance(w.position_m);
      if (d < 0.0) return KeepOutViolation{i, w.time_s, c.name, -d};
    }
  }
  return std::nullopt;
}

std::string Workspace::check(const Eigen::Vector3d& p_m) const {
  char buf[200];
  if (!p_m.allFinite()) return "position is not finite";
  const double r = (p_m - shoulder_m).norm();
  if (r > max_radius_m) {
    std::snprintf(buf, sizeof buf, "%.3f m from the shoulder, beyond the reach %.3f m", r,
                  max_radius_m);
    return buf;
  }
  if (r < min_radius_m) {
    std::snprintf(buf, sizeof buf, "%.3f m from the shoulder, inside the inner limit %.3f m", r,
                  min_radius_m);
    return buf;
  }
  if (p_m.z() < min_height_m || p_m.z() > max_height_m) {
    std::snprintf(buf, sizeof buf, "height %.3f m outside [%.3f, %.3f] m", p_m.z(), min_height_m,
                  max_height_m);
    return buf;
  }
  return {};
}

std::string Workspace::check_trajectory(const Trajectory& trajectory) const {
  for (std::size_t i = 0; i < trajectory.waypoints.size(); ++i) {
    const std::string why = check(trajectory.waypoints[i].position_m);
    if (!why.empty()) return "waypoint " + std::to_string(i) + ": " + why;
  }
  return {};
}

void ReplanThrottle::planned(double now_s, const Eigen::Vector3d& goal_m) noexcept {
  has_plan_ = true;
  last_time_s_ = now_s;
  last_goal_m_ = goal_m;
}

bool ReplanThrottle::should_replan(double now_s, const Eigen::Vector3d& goal_m) const noexcept {
  if (!has_plan_) return true;
  if (now_s - last_time_s_ < min_interval_s_) return false;
  return (goal_m - last_goal_m_).norm() > min_goal_shift_m_;
}

}  // namespace datethin::motion
