#include "datethin/motion/similarity.hpp"

#include <cmath>

namespace datethin::motion {

Eigen::Matrix3d direction_frame(const Eigen::Vector3d& unit_direction) {
  Eigen::Vector3d ref = Eigen::Vector3d::UnitZ();
  if (unit_direction.cross(ref).norm() < 1e-6) ref = Eigen::Vector3d::UnitX();  // vertical motion
  const Eigen::Vector3d e2 = ref.cross(unit_direction).normalized();
  Eigen::Matrix3d f;
  f.col(0) = unit_direction;
  f.col(1) = e2;
  f.col(2) = unit_direction.cross(e2);
  return f;
}

Similarity similarity_for(const Eigen::Vector3d& demo_start_m, const Eigen::Vector3d& demo_goal_m,
                          const Eigen::Vector3d& new_start_m, const Eigen::Vector3d& new_goal_m) {
  Similarity sim;
  sim.demo_start_m = demo_start_m;
  sim.new_start_m = new_start_m;
  const Eigen::Vector3d d_demo = demo_goal_m - demo_start_m;
  const Eigen::Vector3d d_new = new_goal_m - new_start_m;
  const double n_demo = d_demo.norm();
  const double n_new = d_new.norm();
  if (n_demo < kMinDisplacementM) {
    return sim;  // translation only
  }
  if (n_new < kMinDisplacementM) {
    sim.scale = 0.0;
    return sim;
  }
  sim.scale = n_new / n_demo;
  // Frames built from the direction and world up compose exactly (R_ac = R_bc R_ab), unlike the
  // minimal rotation, whose roll about the direction depends on the path taken.
  sim.rotation = direction_frame(d_new / n_new) * direction_frame(d_demo / n_demo).transpose();
  return sim;
}

}  // namespace datethin::motion
