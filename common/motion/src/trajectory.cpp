#include "datethin/motion/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace datethin::motion {

Waypoint Trajectory::sample(double time_s) const {
  if (waypoints.empty()) throw std::logic_error("Trajectory::sample on an empty trajectory");
  if (time_s <= waypoints.front().time_s) return waypoints.front();
  if (time_s >= waypoints.back().time_s) return waypoints.back();
  const auto it = std::upper_bound(waypoints.begin(), waypoints.end(), time_s,
                                   [](double t, const Waypoint& w) { return t < w.time_s; });
  const Waypoint& b = *it;
  const Waypoint& a = *(it - 1);
  const double u = (time_s - a.time_s) / (b.time_s - a.time_s);
  Waypoint w;
  w.time_s = time_s;
  w.position_m = a.position_m + u * (b.position_m - a.position_m);
  w.velocity_mps = a.velocity_mps + u * (b.velocity_mps - a.velocity_mps);
  w.acceleration_mps2 = a.acceleration_mps2 + u * (b.acceleration_mps2 - a.acceleration_mps2);
  w.tool_orientation = a.tool_orientation.slerp(u, b.tool_orientation);
  return w;
}

std::size_t peak_speed_index(const Trajectory& trajectory) {
  if (trajectory.waypoints.empty())
    throw std::logic_error("peak_speed_index on an empty trajectory");
  std::size_t best = 0;
  double best_speed = -1.0;
  for (std::size_t i = 0; i < trajectory.waypoints.size(); ++i) {
    const double v = trajectory.waypoints[i].velocity_mps.norm();
    if (v > best_speed) {
      best_speed = v;
      best = i;
    }
  }
  return best;
}

std::size_t cut_index(const Trajectory& trajectory) {
  if (trajectory.waypoints.empty()) throw std::logic_error("cut_index on an empty trajectory");
  double best_m = std::numeric_limits<double>::infinity();
  for (const Waypoint& w : trajectory.waypoints)
    best_m = std::min(best_m, (w.position_m - trajectory.goal_m).norm());
  std::size_t best = 0;
  for (std::size_t i = 0; i < trajectory.waypoints.size(); ++i) {
    if ((trajectory.waypoints[i].position_m - trajectory.goal_m).norm() <= best_m + 1e-9) best = i;
  }
  return best;
}

void write_trajectory_csv(const std::string& path, const Trajectory& trajectory) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out.precision(17);
  out << "t,x,y,z,vx,vy,vz\n";
  for (const Waypoint& w : trajectory.waypoints) {
    out << w.time_s << ',' << w.position_m.x() << ',' << w.position_m.y() << ',' << w.position_m.z()
        << ',' << w.velocity_mps.x() << ',' << w.velocity_mps.y() << ',' << w.velocity_mps.z()
        << '\n';
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace datethin::motion
