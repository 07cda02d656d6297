#include "datethin/motion/similarity.hpp"

#include <cmath>

namespace datethin::motion {

Similarity similarityFor(const Eigen::Vector3d& demo_start_m, const Eigen::Vector3d& demo_goal_m,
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
  const Eigen::Vector3d a = d_demo / n_demo;
  const Eigen::Vector3d b = d_new / n_new;
  const double c = a.dot(b);
  if (c < -1.0 + 1e-12) {
    // Antiparallel: FromTwoVectors picks an arbitrary axis; choose a reproducible one.
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(a);
    if (axis.norm() < 1e-6) axis = Eigen::Vector3d::UnitX().cross(a);
    sim.rotation = Eigen::AngleAxisd(M_PI, axis.normalized()).toRotationMatrix();
  } else {
    sim.rotation = Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
  }
  return sim;
}

}  // namespace datethin::motion
