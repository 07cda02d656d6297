#pragma once
// Thinning outcome from plain geometry (DESIGN 4.0): the cut is the plane through the tool's final
// position, normal to the cut direction AS; what stays on the rachis side of it is kept.

#include <Eigen/Core>

#include <vector>

namespace datethin::robot {

struct CutGeometry {
  Eigen::Vector3d bundling_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d cut_direction =
      Eigen::Vector3d::UnitX();          ///< from the bundling point outward (normalised here)
  double true_remaining_length_m = 0.0;  ///< L from the bunch truth
  std::vector<Eigen::Vector3d> bottom_cluster_fruitlets_m;
  int target_fruitlets_left = 0;
};

struct CutScore {
  double movement_error_m = 0.0;   ///< |tool final - goal|
  double achieved_length_m = 0.0;  ///< (tool final - bundling point) . direction
  double length_error_m = 0.0;     ///< achieved - true L (signed)
  int fruitlets_left = 0;          ///< strictly on the rachis side of the cut plane
  int fruitlet_error = 0;          ///< left - target (signed)
};

CutScore score_cut(const Eigen::Vector3d& tool_final_m, const Eigen::Vector3d& goal_m,
                   const CutGeometry& geometry);

/// The thinning goal: bundling point + L along the cut direction.
Eigen::Vector3d cut_goal(const Eigen::Vector3d& bundling_point_m,
                         const Eigen::Vector3d& cut_direction, double remaining_length_m);

}  // namespace datethin::robot
