#include "datethin/bunch/ground_truth.hpp"

namespace datethin::bunch {

int fruitlet_load(const Bunch& bunch) { return count_fruitlets(bunch); }

Eigen::Vector3d kth_fruitlet_or_tip_cm(const Spikelet& spikelet, int k) {
  if (k >= 1 && static_cast<std::size_t>(k) <= spikelet.fruitlets.size()) {
    return spikelet.fruitlets[static_cast<std::size_t>(k - 1)].center_cm;
  }
  return spikelet.curve_cm.back();
}

double remaining_length_cm(const Bunch& bunch, int kept_fruitlets) {
  double sum = 0.0;
  int count = 0;
  for (const auto& spikelet : bunch.spikelets) {
    if (spikelet.cluster != Cluster::bottom) continue;
    sum += (kth_fruitlet_or_tip_cm(spikelet, kept_fruitlets) - spikelet.curve_cm.front()).norm();
    ++count;
  }
  return count > 0 ? sum / count : 0.0;
}

double remaining_length_cm(const Bunch& bunch) {
  return remaining_length_cm(bunch, table2(bunch.whorl, bunch.epoch).kept_fruitlets_per_bottom_spikelet);
}

Eigen::Vector3d bundling_point_cm(const Bunch& /*bunch*/) { return Eigen::Vector3d::Zero(); }

Eigen::Vector3d to_base_m(const Eigen::Isometry3d& base_T_bunch, const Eigen::Vector3d& point_cm) {
  return base_T_bunch * (0.01 * point_cm);
}

Eigen::Vector3d bundling_point_base_m(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch) {
  return to_base_m(base_T_bunch, bundling_point_cm(bunch));
}

int fruits_left_after_cut(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch, const CutPlane& cut) {
  const Eigen::Vector3d n = cut.normal_base.normalized();
  const double rachis_side = (bundling_point_base_m(bunch, base_T_bunch) - cut.goal_base_m).dot(n);
  // The sign of the bundling point's side; a plane through the bundling point keeps nothing.
  if (rachis_side == 0.0) return 0;
  const double sign = rachis_side > 0.0 ? 1.0 : -1.0;
  int left = 0;
  for (const auto& spikelet : bunch.spikelets) {
    if (spikelet.cluster != Cluster::bottom) continue;
    for (const auto& fruitlet : spikelet.fruitlets) {
      if (sign * (to_base_m(base_T_bunch, fruitlet.center_cm) - cut.goal_base_m).dot(n) > 0.0) ++left;
    }
  }
  return left;
}

Silhouette silhouette(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch, const GeometryRules& rules) {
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
  out.rachis.points_m = {to_base_m(base_T_bunch, Eigen::Vector3d::Zero()),
                         to_base_m(base_T_bunch, bunch.rachis.viewed_length_cm * bunch.rachis.axis())};
  return out;
}

}  // namespace datethin::bunch
