#include "datethin/bunch/ground_truth.hpp"

#include <algorithm>

namespace datethin::bunch {

int fruitlet_load(const Bunch& bunch) {
  return count_fruitlets(bunch);
}

double remaining_length_cm(const Bunch& bunch, const Eigen::Vector3d& axis_bunch,
                           int kept_fruitlets) {
  // The bundling point is the bunch frame's origin: a point's axial distance is its dot product.
  double sum = 0.0;
  int count = 0;
  for (const auto& spikelet : bunch.spikelets) {
    if (spikelet.cluster != Cluster::bottom) continue;
    double axial = 0.0;
    if (kept_fruitlets >= 1 &&
        static_cast<std::size_t>(kept_fruitlets) <= spikelet.fruitlets.size()) {
      axial = spikelet.fruitlets[static_cast<std::size_t>(kept_fruitlets - 1)].center_cm.dot(
          axis_bunch);
    } else {
      axial = -1e300;
      for (const auto& p : spikelet.curve_cm) axial = std::max(axial, p.dot(axis_bunch));
      for (const auto& f : spikelet.fruitlets) axial = std::max(axial, f.center_cm.dot(axis_bunch));
    }
    sum += axial;
    ++count;
  }
  return count > 0 ? sum / count : 0.0;
}

double remaining_length_cm(const Bunch& bunch, const Eigen::Vector3d& axis_bunch) {
  return remaining_length_cm(bunch, axis_bunch,
                             table2(bunch.whorl, bunch.epoch).kept_fruitlets_per_bottom_spikelet);
}

double first_fruitlet_distance_cm(const Bunch& bunch, const Eigen::Vector3d& axis_bunch) {
  double sum = 0.0;
  int count = 0;
  for (const auto& spikelet : bunch.spikelets) {
    if (spikelet.cluster != Cluster::bottom || spikelet.fruitlets.empty()) continue;
    sum += spikelet.fruitlets.front().center_cm.dot(axis_bunch);
    ++count;
  }
  return count > 0 ? sum / count : 0.0;
}

Eigen::Vector3d bundling_point_cm(const Bunch& /*bunch*/) {
  return Eigen::Vector3d::Zero();
}

Eigen::Vector3d to_base_m(const Eigen::Isometry3d& base_T_bunch, const Eigen::Vector3d& point_cm) {
  return base_T_bunch * (0.01 * point_cm);
}

Eigen::Vector3d bundling_point_base_m(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch) {
  return to_base_m(base_T_bunch, bundling_point_cm(bunch));
}

int fruits_left_after_cut(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                          const CutPlane& cut) {
  const Eigen::Vector3d n = cut.normal_base.normalized();
  const double rachis_side = (bundling_point_base_m(bunch, base_T_bunch) - cut.goal_base_m).dot(n);
  // The sign of the bundling point's side; a plane through the bundling point keeps nothing.
  if (rachis_side == 0.0) return 0;
  const double sign = rachis_side > 0.0 ? 1.0 : -1.0;
  int left = 0;
  for (const auto& spikelet : bunch.spikelets) {
    if (spikelet.cluster != Cluster::bottom) continue;
    for (const auto& fruitlet : spikelet.fruitlets) {
      if (sign * (to_base_m(base_T_bunch, fruitlet.center_cm) - cut.goal_base_m).dot(n) > 0.0)
        ++left;
    }
  }
  return left;
}

int target_fruits_left(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                       const Eigen::Vector3d& axis_base) {
  const Eigen::Vector3d axis_bunch = base_T_bunch.linear().transpose() * axis_base;
  const Eigen::Vector3d goal = bundling_point_base_m(bunch, base_T_bunch) +
                               0.01 * remaining_length_cm(bunch, axis_bunch) * axis_base;
  return fruits_left_after_cut(bunch, base_T_bunch, CutPlane{goal, axis_base});
}

Silhouette silhouette(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                      const GeometryRules& rules) {
  Silhouette out;
  out.spikelets.reserve(bunch.spikelets.size());
  for (const auto& spikelet : bunch.spikelets) {
    Tube tube;
    tube.radius_m = 0.01 * rules.strand_radius_cm;
    tube.points_m.reserve(spikelet.curve_cm.size());
    for (const auto& p : spikelet.curve_cm) tube.points_m.push_back(to_base_m(base_T_bunch, p));
    out.spikelets.push_back(std::move(tube));
    for (const auto& f : spikelet.fruitlets) {
      out.fruitlets.push_back({to_base_m(base_T_bunch, f.center_cm), 0.01 * f.radius_cm});
    }
  }
  out.rachis.radius_m = 0.005 * bunch.rachis.width_cm;
  out.rachis.points_m = {
      to_base_m(base_T_bunch, Eigen::Vector3d::Zero()),
      to_base_m(base_T_bunch, bunch.rachis.viewed_length_cm * bunch.rachis.axis())};
  return out;
}

}  // namespace datethin::bunch
