#include <cmath>

#include <gtest/gtest.h>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/ground_truth.hpp"

namespace db = datethin::bunch;

namespace {

// A hand-made bunch: one straight bottom spikelet hanging along -z with a fruitlet every cm from
// 1 to 20 cm, and one middle-cluster spikelet with 5 fruitlets.
db::Bunch straight_bunch() {
  db::Bunch b;
  b.whorl = db::Whorl::first;
  b.epoch = db::Epoch::first;
  b.rachis.viewed_length_cm = 20;
  b.rachis.width_cm = 2.5;
  db::Spikelet s;
  s.cluster = db::Cluster::bottom;
  for (int i = 0; i < db::kSpikeletCurvePoints; ++i) s.curve_cm.emplace_back(0.0, 0.0, -0.1 * i);
  s.length_cm = 24.9;
  for (int i = 1; i <= 20; ++i)
    s.fruitlets.push_back({Eigen::Vector3d(0.0, 0.0, -1.0 * i), 1.0, 1.0 * i});
  b.spikelets.push_back(s);
  db::Spikelet m = s;
  m.cluster = db::Cluster::middle;
  m.fruitlets.resize(5);
  b.spikelets.push_back(m);
  b.spikelets_per_cluster = {1, 1, 0};
  return b;
}

}  // namespace

TEST(GroundTruth, RemainingLengthIsTheAxialDistanceToTheKthFruitlet) {
  const db::Bunch b = straight_bunch();
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  EXPECT_DOUBLE_EQ(db::remaining_length_cm(b, down), 12.0);  // 1st/1st keeps 12
  EXPECT_DOUBLE_EQ(db::remaining_length_cm(b, down, 5), 5.0);
  EXPECT_EQ(db::fruitlet_load(b), 25);
}

TEST(GroundTruth, RemainingLengthOfASpikeletWithFewerThanKFruitletsIsItsFarthestPoint) {
  const db::Bunch b = straight_bunch();
  // Nothing of it is cut: the tip of the 24.9 cm strand, the farthest point along the axis.
  EXPECT_NEAR(db::remaining_length_cm(b, -Eigen::Vector3d::UnitZ(), 30), 24.9, 1e-12);
}

TEST(GroundTruth, RemainingLengthShrinksByTheCosineOfAnAxisTurnedAway) {
  const db::Bunch b = straight_bunch();
  const double a = 0.3;
  const Eigen::Vector3d axis(std::sin(a), 0.0, -std::cos(a));
  EXPECT_NEAR(db::remaining_length_cm(b, axis), 12.0 * std::cos(a), 1e-12);
}

TEST(GroundTruth, FirstFruitletDistanceIsTheAxialDistanceToTheFirstFruitlet) {
  const db::Bunch b = straight_bunch();  // the middle cluster's spikelet does not count
  EXPECT_DOUBLE_EQ(db::first_fruitlet_distance_cm(b, -Eigen::Vector3d::UnitZ()), 1.0);
  db::Bunch bare = b;
  for (auto& s : bare.spikelets) s.fruitlets.clear();
  EXPECT_DOUBLE_EQ(db::first_fruitlet_distance_cm(bare, -Eigen::Vector3d::UnitZ()), 0.0);
}

TEST(GroundTruth, TargetFruitsLeftCutsAtLAlongTheAxis) {
  const db::Bunch b = straight_bunch();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(1.5, 0.2, 1.4);
  // L = 12 cm along -z: the plane sits on the 12th fruitlet's centre, which is not on the rachis
  // side.
  EXPECT_EQ(db::target_fruits_left(b, pose, -Eigen::Vector3d::UnitZ()), 11);
}

TEST(GroundTruth, FruitsLeftCountsBottomClusterOnRachisSide) {
  const db::Bunch b = straight_bunch();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(1.5, 0.2, 1.4);
  const Eigen::Vector3d bp = db::bundling_point_base_m(b, pose);
  EXPECT_TRUE(bp.isApprox(Eigen::Vector3d(1.5, 0.2, 1.4)));
  // Cut 10.5 cm below the bundling point, normal pointing either way: 10 fruitlets stay.
  EXPECT_EQ(db::fruits_left_after_cut(
                b, pose, {bp - Eigen::Vector3d(0, 0, 0.105), Eigen::Vector3d::UnitZ()}),
            10);
  EXPECT_EQ(db::fruits_left_after_cut(
                b, pose, {bp - Eigen::Vector3d(0, 0, 0.105), -Eigen::Vector3d::UnitZ()}),
            10);
  // Below everything: the whole bottom cluster; the middle cluster is always removed.
  EXPECT_EQ(db::fruits_left_after_cut(b, pose,
                                      {bp - Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d::UnitZ()}),
            20);
  // A rotated pose moves the fruit with it.
  pose.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d down = pose.linear() * -Eigen::Vector3d::UnitZ();
  EXPECT_EQ(db::fruits_left_after_cut(b, pose, {bp + 0.035 * down, down}), 3);
}

TEST(GroundTruth, GeneratedBunchCutAtLKeepsAboutKPerSpikelet) {
  const db::Bunch b = db::generate_bunch(db::Whorl::first, db::Epoch::first, 77);
  const Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Cut each spikelet individually at its 12th fruitlet: summed over spikelets the 12-per-spikelet
  // count must come back (up to neighbours of the spiral straddling the plane).
  int kept = 0;
  int spikelets = 0;
  for (const auto& s : b.spikelets) {
    if (s.cluster != db::Cluster::bottom || s.fruitlets.size() < 14) continue;
    db::Bunch single = b;
    single.spikelets = {s};
    const Eigen::Vector3d base = s.curve_cm.front();
    const Eigen::Vector3d dir = (s.fruitlets[11].center_cm - base).normalized();
    const Eigen::Vector3d goal_cm = base + dir * ((s.fruitlets[11].center_cm - base).norm() + 0.01);
    kept += db::fruits_left_after_cut(single, pose, {db::to_base_m(pose, goal_cm), dir});
    ++spikelets;
  }
  ASSERT_GT(spikelets, 20);
  EXPECT_NEAR(static_cast<double>(kept) / spikelets, 12.0, 2.0);
}

TEST(GroundTruth, SilhouetteHasEveryTubeAndSphere) {
  const db::Bunch b = db::generate_bunch(db::Whorl::second, db::Epoch::third, 5);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(2, 0, 1);
  const db::Silhouette sil = db::silhouette(b, pose);
  EXPECT_EQ(sil.spikelets.size(), b.spikelets.size());
  EXPECT_EQ(static_cast<int>(sil.fruitlets.size()), db::fruitlet_load(b));
  for (const auto& t : sil.spikelets)
    ASSERT_EQ(t.points_m.size(), static_cast<std::size_t>(db::kSpikeletCurvePoints));
  EXPECT_TRUE(sil.spikelets.front().points_m.front().isApprox(
      db::to_base_m(pose, b.spikelets.front().curve_cm.front())));
  EXPECT_NEAR(sil.fruitlets.front().radius_m,
              0.01 * b.spikelets.front().fruitlets.front().radius_cm, 1e-15);
  EXPECT_TRUE(sil.rachis.points_m.front().isApprox(Eigen::Vector3d(2, 0, 1)));
}

TEST(Geometry, BezierEndsAtItsEndPoints) {
  const std::array<Eigen::Vector3d, 4> v{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                                         Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(0, 1, 2)};
  const auto pts = db::bezier_points(v, 250);
  ASSERT_EQ(pts.size(), 250U);
  EXPECT_TRUE(pts.front().isApprox(v[0]));
  EXPECT_TRUE(pts.back().isApprox(v[3]));
  // Matrix form of eq. 7 at t = 0.5: (V0 + 3 V1 + 3 V2 + V3) / 8.
  const auto mid = db::bezier_points(v, 3)[1];
  EXPECT_TRUE(mid.isApprox((v[0] + 3 * v[1] + 3 * v[2] + v[3]) / 8.0));
}

TEST(Geometry, SpikeletBasesOnTheirClusterRings) {
  const db::Bunch b = db::generate_bunch(db::Whorl::first, db::Epoch::first, 9);
  const auto& p = b.parameters;
  const Eigen::Matrix3d to_rachis = b.rachis.rotation.transpose();
  for (const auto& s : b.spikelets) {
    const auto k = static_cast<std::size_t>(s.cluster);
    const Eigen::Vector3d local = to_rachis * s.curve_cm.front();
    EXPECT_NEAR(local.z(), -p.p8_cluster_offset_fraction[k] * p.p4_hidden_rachis_length_cm, 1e-9);
    const double shrink = 1.0 - p.p8_cluster_offset_fraction[k];
    const double ellipse = std::pow(local.x() / (0.5 * p.p2_rachis_depth_cm * shrink), 2) +
                           std::pow(local.y() / (0.5 * p.p1_rachis_width_cm * shrink), 2);
    EXPECT_NEAR(ellipse, 1.0, 1e-9);
    // Spikelets hang: the tip is below the base in the bunch frame for a 1st-epoch bunch.
    EXPECT_LT(s.curve_cm.back().z(), s.curve_cm.front().z());
  }
  // Tip spread: bottom tips at about half the clamp width p12 from the axis.
  double spread = 0.0;
  int n = 0;
  for (const auto& s : b.spikelets) {
    if (s.cluster != db::Cluster::bottom) continue;
    const Eigen::Vector3d tip = to_rachis * s.curve_cm.back();
    spread += std::hypot(tip.x(), tip.y());
    ++n;
  }
  EXPECT_NEAR(spread / n, 0.5 * p.p12_clamp_width_cm, 0.3 * 0.5 * p.p12_clamp_width_cm);
}

TEST(Geometry, FruitletsNearTheirSpikelet) {
  const db::Bunch b = db::generate_bunch(db::Whorl::first, db::Epoch::first, 13);
  const double spiral =
      std::max(b.parameters.p11_spikelet_radius_cm - b.parameters.p15_fruitlet_radius_cm, 0.35);
  for (const auto& s : b.spikelets) {
    for (const auto& f : s.fruitlets) {
      double best = 1e9;
      for (const auto& p : s.curve_cm) best = std::min(best, (p - f.center_cm).norm());
      ASSERT_NEAR(best, spiral, 0.2);
      ASSERT_GT(f.arc_cm, s.first_fruitlet_distance_cm - 1e-9);
    }
  }
}

TEST(FirstFruitletReading, PerBunchKeepsEverySpikeletNearTheBunchsDraw) {
  const db::Bunch b = db::generate_bunch(db::Whorl::first, db::Epoch::first, 31);
  const double p14 = b.parameters.p14_first_fruitlet_distance_cm;
  for (const auto& s : b.spikelets) {
    ASSERT_LE(std::abs(s.first_fruitlet_distance_cm - p14),
              2.0 * 0.05 * p14 + 1e-9);  // clipped at 2 sigma
  }
}

TEST(FirstFruitletReading, PerSpikeletDrawsEachSpikeletFromTheTable) {
  db::GeometryRules rules;
  rules.first_fruitlet = db::FirstFruitletReading::per_spikelet;
  const db::Bunch b = db::generate_bunch(db::Whorl::first, db::Epoch::first, 31, rules);
  const db::Distribution& table =
      db::table2(db::Whorl::first, db::Epoch::first).p14_first_fruitlet_distance_cm;
  const double p14 = b.parameters.p14_first_fruitlet_distance_cm;
  int far_from_bunch = 0;
  for (const auto& s : b.spikelets) {
    EXPECT_GE(s.first_fruitlet_distance_cm, table.a);  // triangular: minimum a, maximum c
    EXPECT_LE(s.first_fruitlet_distance_cm, table.c);
    if (std::abs(s.first_fruitlet_distance_cm - p14) > 0.1 * p14) ++far_from_bunch;
  }
  EXPECT_GT(far_from_bunch, static_cast<int>(b.spikelets.size()) / 4);
}
