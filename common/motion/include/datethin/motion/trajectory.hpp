#pragma once
// Planner output: uniformly timed Cartesian waypoints of the tool point, base frame.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

#include "datethin/motion/dmp.hpp"

namespace datethin::motion {

struct Waypoint {
  double time_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();
  Eigen::Quaterniond tool_orientation =
      Eigen::Quaterniond::Identity();  ///< constant per task for now
};

struct Trajectory {
  double dt_s = 0.0;
  double tau_s = 0.0;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  DmpConfig
      dmp_config{};  ///< formulation constants used (part of the planner's output, DESIGN 4.0)
  std::vector<Waypoint> waypoints;

  bool empty() const noexcept { return waypoints.empty(); }
  double duration_s() const noexcept { return waypoints.empty() ? 0.0 : waypoints.back().time_s; }
  /// Linear interpolation in time; clamps outside [0, duration]. Precondition: !empty().
  Waypoint sample(double time_s) const;
};

/// Index of the waypoint with the highest tool speed (the throw's release point, DESIGN 4.0).
/// Precondition: !trajectory.empty().
std::size_t peak_speed_index(const Trajectory& trajectory);

/// Index of the cut waypoint of a thinning trajectory: the one closest to goal_m (the cut point);
/// of several equally close (within 1e-9 m), the last, so a dwell on the cut point ends at its
/// end. A plain TDMP plan that ends on its goal cuts at (about) its last waypoint; the planner's
/// cut motion (cut_approach.hpp) at the end of the dwell, before the retreat. arm-sim scores the
/// cut where the tool is at this waypoint's time. Precondition: !trajectory.empty().
std::size_t cut_index(const Trajectory& trajectory);

/// Writes `t,x,y,z,vx,vy,vz` (header included). Throws std::runtime_error naming the file on
/// failure.
void write_trajectory_csv(const std::string& path, const Trajectory& trajectory);

}  // namespace datethin::motion
