#pragma once
// Ground truth of a bunch: what the robot is scored against (BunchTruth in DESIGN 3).
//
// Robot base frame: z up, x forward from the robot toward the bunch, y to the robot's left;
// metres. A bunch is placed in it by `base_T_bunch` (rotation and translation in metres; the bunch
// frame's own coordinates are cm, see bunch.hpp).
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datethin/bunch/bunch.hpp"

namespace datethin::bunch {

/// Fruitlet load FL: the number of attached fruitlets on the whole bunch.
[[nodiscard]] int fruitlet_load(const Bunch& bunch);

/// Remaining spikelet length L (DESIGN 4.0), axial: the mean, over the bottom-cluster spikelets,
/// of the distance along `axis_bunch` (unit, bunch frame: the spikelets' axis turned into the
/// camera's frontal plane) from the bundling point to the centre of the spikelet's k-th fruitlet,
/// k = table2(whorl, epoch).kept_fruitlets_per_bottom_spikelet (12 for 1st whorl / 1st epoch). A
/// spikelet with fewer than k fruitlets counts with the largest axial distance of any of its
/// points: the cut leaves it whole. 0 when the bunch has no bottom spikelet.
[[nodiscard]] double remaining_length_cm(const Bunch& bunch, const Eigen::Vector3d& axis_bunch);
/// Same with an explicit k.
[[nodiscard]] double remaining_length_cm(const Bunch& bunch, const Eigen::Vector3d& axis_bunch,
                                         int kept_fruitlets);

/// The reference of FD (DESIGN 4.3): the mean, over the bottom-cluster spikelets that carry a
/// fruitlet, of the axial distance from the bundling point to the centre of the first one. 0 when
/// none does.
[[nodiscard]] double first_fruitlet_distance_cm(const Bunch& bunch,
                                                const Eigen::Vector3d& axis_bunch);

/// Where the spikelets leave the rachis: the centre of the bottom cluster ring, the bunch frame
/// origin.
[[nodiscard]] Eigen::Vector3d bundling_point_cm(const Bunch& bunch);
[[nodiscard]] Eigen::Vector3d bundling_point_base_m(const Bunch& bunch,
                                                    const Eigen::Isometry3d& base_T_bunch);

/// A bunch-frame point in cm -> base frame in m.
[[nodiscard]] Eigen::Vector3d to_base_m(const Eigen::Isometry3d& base_T_bunch,
                                        const Eigen::Vector3d& point_cm);

/// A cut: the plane through `goal_base_m` with normal `normal_base` (any length > 0).
struct CutPlane {
  Eigen::Vector3d goal_base_m{Eigen::Vector3d::Zero()};
  Eigen::Vector3d normal_base{Eigen::Vector3d::UnitZ()};
};

/// Fruits left after thinning with `cut` (DESIGN 4.0): thinning removes the inner (middle and top)
/// clusters and shortens the bottom cluster, so the fruits left are the bottom-cluster fruitlets
/// whose centres lie on the bundling point's side of the plane.
[[nodiscard]] int fruits_left_after_cut(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                                        const CutPlane& cut);

/// The fruits a perfect cut keeps: the cut through bundling point + L along `axis_base` (unit,
/// base frame), normal to it (DESIGN 4.0).
[[nodiscard]] int target_fruits_left(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                                     const Eigen::Vector3d& axis_base);

/// The 3-D silhouette perception tests project (DESIGN 4.3): spikelet tubes and fruitlet spheres in
/// the base frame, metres. Each tube is a polyline with a constant radius (the strand); the rachis
/// is a tube along its axis with the rachis width as diameter.
struct Sphere {
  Eigen::Vector3d center_m{Eigen::Vector3d::Zero()};
  double radius_m{};
};
struct Tube {
  std::vector<Eigen::Vector3d> points_m;
  double radius_m{};
};
struct Silhouette {
  std::vector<Tube> spikelets;
  std::vector<Sphere> fruitlets;
  Tube rachis;  ///< viewed rachis, from the bundling point toward the tree
};
[[nodiscard]] Silhouette silhouette(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                                    const GeometryRules& rules = {});

}  // namespace datethin::bunch
