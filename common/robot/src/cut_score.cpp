#include "datethin/robot/cut_score.hpp"

#include <stdexcept>

namespace datethin::robot {

Eigen::Vector3d cut_goal(const Eigen::Vector3d& bundling_point_m,
                         const Eigen::Vector3d& cut_direction, double remaining_length_m) {
  const double n = cut_direction.norm();
  if (!(n > 0.0)) throw std::invalid_argument("cut_goal: cut direction has zero length");
  return bundling_point_m + remaining_length_m * cut_direction / n;
}

CutScore score_cut(const Eigen::Vector3d& tool_final_m, const Eigen::Vector3d& goal_m,
                   const CutGeometry& g) {
  const double n = g.cut_direction.norm();
  if (!(n > 0.0)) throw std::invalid_argument("score_cut: cut direction has zero length");
  const Eigen::Vector3d dir = g.cut_direction / n;
  CutScore s;
  s.movement_error_m = (tool_final_m - goal_m).norm();
  s.achieved_length_m = (tool_final_m - g.bundling_point_m).dot(dir);
  s.length_error_m = s.achieved_length_m - g.true_remaining_length_m;
  for (const Eigen::Vector3d& p : g.bottom_cluster_fruitlets_m) {
    if ((p - tool_final_m).dot(dir) < 0.0) ++s.fruitlets_left;
  }
  s.fruitlet_error = s.fruitlets_left - g.target_fruitlets_left;
  return s;
}

}  // namespace datethin::robot
