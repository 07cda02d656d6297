#pragma once
// Similarity transform p' = new_start + s R (p - demo_start) used by TDMP and by ShapeScaling::kSimilarity.
//   s = |new_goal - new_start| / |demo_goal - demo_start|
//   R = the minimal rotation (about their common normal) carrying the demo direction onto the new one.
// Degenerate cases (documented in docs/motion.md):
//   - demo displacement < kMinDisplacementM: no direction or scale to carry -> s = 1, R = I (translation).
//   - new displacement < kMinDisplacementM (goal == start): s = 0 -> the demo collapses onto the start.
//   - antiparallel directions: rotation by pi about an axis perpendicular to the demo direction,
//     chosen as the one closest to world z x d (keeps "up" meaningful), else world x.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace datethin::motion {

inline constexpr double kMinDisplacementM = 1e-9;

struct Similarity {
  Eigen::Vector3d demo_start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d new_start_m = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();

  Eigen::Matrix3d linear() const { return scale * rotation; }
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return new_start_m + scale * (rotation * (p - demo_start_m)); }
};

Similarity similarityFor(const Eigen::Vector3d& demo_start_m, const Eigen::Vector3d& demo_goal_m,
                         const Eigen::Vector3d& new_start_m, const Eigen::Vector3d& new_goal_m);

}  // namespace datethin::motion
