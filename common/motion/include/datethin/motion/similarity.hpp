#pragma once
// Similarity transform p' = new_start + s R (p - demo_start) used by TDMP and by
// ShapeScaling::similarity.
//   s = |new_goal - new_start| / |demo_goal - demo_start|
//   R = F(d_new) F(d_demo)^T, F(d) = [d, u x d / |u x d|, d x (u x d) / |u x d|] with u = world z:
//       carries the demo direction onto the new one and keeps the path's plane through "up" upright
//       (no roll about the direction). R composes exactly, so plans are invariant under
//       translation, uniform scaling and rotation about world z of start and goal.
// Degenerate cases (documented in docs/motion.md):
//   - demo displacement < kMinDisplacementM: no direction or scale to carry -> s = 1, R = I
//   (translation).
//   - new displacement < kMinDisplacementM (goal == start): s = 0 -> the demo collapses onto the
//   start.
//   - a vertical direction (|d x z| < 1e-6 |d|): u = world x instead (the roll is then ill-defined;
//     near-vertical demos or goals turn quickly about the vertical, see docs/motion.md).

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
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const {
    return new_start_m + scale * (rotation * (p - demo_start_m));
  }
};

/// Orthonormal frame whose first column is unit_direction (see above).
Eigen::Matrix3d direction_frame(const Eigen::Vector3d& unit_direction);

Similarity similarity_for(const Eigen::Vector3d& demo_start_m, const Eigen::Vector3d& demo_goal_m,
                          const Eigen::Vector3d& new_start_m, const Eigen::Vector3d& new_goal_m);

}  // namespace datethin::motion
