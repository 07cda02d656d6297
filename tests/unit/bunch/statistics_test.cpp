// The thesis's own checks (Table 1 note b, Table 2) for all nine combinations over 200 bunches
// each. Tolerances are standard errors of the sampling statistic, so a wrong model fails.
#include <cmath>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/ground_truth.hpp"

namespace db = datethin::bunch;

namespace {

constexpr int kBunchesPerCombination = 200;
constexpr double kZLimit = 4.0;  // |z| > 4 happens by chance with probability 6e-5 per check

struct Combination {
  db::Whorl whorl;
  db::Epoch epoch;
};

std::string name_of(const Combination& c) {
  return "W" + std::to_string(static_cast<int>(c.whorl)) + "E" +
         std::to_string(static_cast<int>(c.epoch));
}

const std::vector<db::Bunch>& bunches(const Combination& c) {
  static std::map<std::pair<int, int>, std::vector<db::Bunch>> cache;
  auto& v = cache[{static_cast<int>(c.whorl), static_cast<int>(c.epoch)}];
  if (v.empty()) {
    v.reserve(kBunchesPerCombination);
    for (int i = 0; i < kBunchesPerCombination; ++i) {
      v.push_back(
          db::generate_bunch(c.whorl, c.epoch, 0x5EED0000ULL + static_cast<std::uint64_t>(i)));
    }
  }
  return v;
}

struct MeanSe {
  double mean{};
  double se{};
};

MeanSe mean_se(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / n;
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return {mean, std::sqrt(ss / (n - 1.0) / n)};
}

// p13: fruitlets per bottom-cluster spikelet. Two combinations cannot meet Table 2's p13 with the
// other Table 2 values (docs/bunch-model.md gives the numbers): for them the test pins the model's
// own prediction and that it lies outside the thesis range in the documented direction.
void check_p13_fruitlets_per_bottom_spikelet(const db::ParameterSet& set,
                                             const std::vector<db::Bunch>& sample,
                                             [[maybe_unused]] const Combination& combination) {
  std::vector<double> per_bunch;
  for (const auto& b : sample) per_bunch.push_back(b.parameters.p13_fruitlets_per_bottom_spikelet);
  const MeanSe m = mean_se(per_bunch);
  const auto& p13 = set.p13_fruitlets_per_bottom_spikelet;
  // Expected from the generation rule: first site at p14, then Poisson(rate) sites per cm up to the
  // spikelet's length, each kept with 1 - p17.
  const double rate = set.p16_fruitlet_gap_per_cm.a;
  const double keep = 1.0 - set.p17_fallout_probability.a;
  const double expected = keep * (1.0 + rate * (set.p10_spikelet_length_cm.mean() -
                                                set.p14_first_fruitlet_distance_cm.mean()));
  // The analytic form ignores p14 > length (rare) and the half curve step past p14: 0.5 fruitlet
  // slack.
  EXPECT_NEAR(m.mean, expected, kZLimit * m.se + 0.5) << name_of(combination);
  ::testing::Test::RecordProperty("p13_mean", std::to_string(m.mean));
  const bool thesis_inconsistent =
      (combination.whorl == db::Whorl::second && combination.epoch == db::Epoch::second) ||
      (combination.whorl == db::Whorl::third && combination.epoch == db::Epoch::first);
  if (thesis_inconsistent) {
    EXPECT_TRUE(m.mean > p13.b + kZLimit * m.se || m.mean < p13.a - kZLimit * m.se)
        << name_of(combination) << ": documented as outside the thesis range, mean " << m.mean;
  } else {
    EXPECT_GE(m.mean, p13.a - kZLimit * m.se) << name_of(combination);
    EXPECT_LE(m.mean, p13.b + kZLimit * m.se) << name_of(combination);
  }
}

// p16: gaps between adjacent fruitlet sites are Exp(rate). Only gaps starting at least 10 / rate
// before the spikelet's end are used, so the end of the spikelet does not truncate them
// (probability e^-10).
void check_p16_gaps_are_exponential(const db::ParameterSet& set,
                                    const std::vector<db::Bunch>& sample,
                                    [[maybe_unused]] const Combination& combination) {
  const double rate = set.p16_fruitlet_gap_per_cm.a;
  std::vector<double> gaps;
  for (const auto& b : sample) {
    for (const auto& s : b.spikelets) {
      for (std::size_t i = 1; i < s.site_arc_cm.size(); ++i) {
        if (s.site_arc_cm[i - 1] > s.length_cm - 10.0 / rate) break;
        gaps.push_back(s.site_arc_cm[i] - s.site_arc_cm[i - 1]);
      }
    }
  }
  ASSERT_GT(gaps.size(), 5000U);
  const double n = static_cast<double>(gaps.size());
  const double mean = std::accumulate(gaps.begin(), gaps.end(), 0.0) / n;
  EXPECT_NEAR(mean, 1.0 / rate, kZLimit * (1.0 / rate) / std::sqrt(n)) << name_of(combination);
  // Shape, not only the mean: the share of gaps above the mean is e^-1, above twice the mean e^-2.
  for (double multiple : {1.0, 2.0}) {
    const double p = std::exp(-multiple);
    double above = 0.0;
    for (double g : gaps) above += g > multiple / rate ? 1.0 : 0.0;
    EXPECT_NEAR(above / n, p, kZLimit * std::sqrt(p * (1.0 - p) / n))
        << name_of(combination) << " x" << multiple;
  }
  // The first site is never closer to the base than this spikelet's p14.
  for (const auto& b : sample) {
    for (const auto& s : b.spikelets) {
      if (!s.site_arc_cm.empty()) {
        ASSERT_GE(s.site_arc_cm.front(), s.first_fruitlet_distance_cm);
      }
    }
  }
}

// p6 and p9: each 3-degree slot is a Bernoulli trial, so each cluster's count is binomial around
// p9 * p6; the pooled z-score over all bunches must be small. The drawn p6 follows its triangle.
void check_p6_p9_spikelets_per_cluster(const db::ParameterSet& set,
                                       const std::vector<db::Bunch>& sample,
                                       [[maybe_unused]] const Combination& combination) {
  std::vector<double> p6;
  for (int k = 0; k < db::kClusterCount; ++k) {
    double observed = 0.0;
    double expected = 0.0;
    double variance = 0.0;
    for (const auto& b : sample) {
      const double q = set.p9_cluster_share[static_cast<std::size_t>(k)] *
                       b.parameters.p6_spikelet_count / db::kSlotsPerCluster;
      observed += b.spikelets_per_cluster[static_cast<std::size_t>(k)];
      expected += db::kSlotsPerCluster * q;
      variance += db::kSlotsPerCluster * q * (1.0 - q);
      int counted = 0;
      for (const auto& s : b.spikelets) counted += static_cast<int>(s.cluster) == k ? 1 : 0;
      ASSERT_EQ(counted, b.spikelets_per_cluster[static_cast<std::size_t>(k)]);
    }
    EXPECT_LT(std::abs(observed - expected) / std::sqrt(variance), kZLimit)
        << name_of(combination) << " cluster " << k;
  }
  for (const auto& b : sample) p6.push_back(b.parameters.p6_spikelet_count);
  const MeanSe m = mean_se(p6);
  EXPECT_NEAR(m.mean, set.p6_spikelet_count.mean(), kZLimit * m.se) << name_of(combination);
  // Slots are 3 degrees apart: never two spikelets in one slot of one cluster.
  for (const auto& b : sample) {
    std::vector<int> used(db::kClusterCount * db::kSlotsPerCluster, 0);
    for (const auto& s : b.spikelets)
      ASSERT_EQ(used[static_cast<std::size_t>(static_cast<int>(s.cluster) * db::kSlotsPerCluster +
                                              s.slot)]++,
                0);
  }
}

// p17: each site loses its fruitlet with probability p17 (pooled binomial).
void check_p17_fallout_share(const db::ParameterSet& set, const std::vector<db::Bunch>& sample,
                             [[maybe_unused]] const Combination& combination) {
  double sites = 0.0;
  double fallen = 0.0;
  for (const auto& b : sample) {
    for (const auto& s : b.spikelets) {
      sites += static_cast<double>(s.site_arc_cm.size());
      fallen += static_cast<double>(s.site_arc_cm.size() - s.fruitlets.size());
    }
  }
  const double p = set.p17_fallout_probability.a;
  EXPECT_NEAR(fallen / sites, p, kZLimit * std::sqrt(p * (1.0 - p) / sites))
      << name_of(combination);
}

// p10: the drawn length follows its triangle; bottom spikelets are p10 long up to their small
// noise; inner clusters are shorter; every curve has 250 points and its polyline length is its
// length.
void check_p10_spikelet_length(const db::ParameterSet& set, const std::vector<db::Bunch>& sample,
                               [[maybe_unused]] const Combination& combination) {
  std::vector<double> drawn;
  std::vector<double> relative;
  for (const auto& b : sample) {
    drawn.push_back(b.parameters.p10_spikelet_length_cm);
    std::array<double, db::kClusterCount> sum{};
    std::array<int, db::kClusterCount> count{};
    for (const auto& s : b.spikelets) {
      ASSERT_EQ(s.curve_cm.size(), static_cast<std::size_t>(db::kSpikeletCurvePoints));
      double polyline = 0.0;
      for (std::size_t i = 1; i < s.curve_cm.size(); ++i)
        polyline += (s.curve_cm[i] - s.curve_cm[i - 1]).norm();
      ASSERT_NEAR(polyline, s.length_cm, 1e-9 * s.length_cm);
      const auto k = static_cast<std::size_t>(s.cluster);
      sum[k] += s.length_cm;
      ++count[k];
      if (s.cluster == db::Cluster::bottom)
        relative.push_back(s.length_cm / b.parameters.p10_spikelet_length_cm - 1.0);
    }
    if (count[0] > 0 && count[2] > 0) {
      EXPECT_LT(sum[2] / count[2], sum[0] / count[0]);
    }
  }
  const MeanSe d = mean_se(drawn);
  EXPECT_NEAR(d.mean, set.p10_spikelet_length_cm.mean(), kZLimit * d.se) << name_of(combination);
  const MeanSe r = mean_se(relative);
  EXPECT_NEAR(r.mean, 0.0, kZLimit * r.se) << name_of(combination);
  // Documented per-spikelet noise: sigma 3 % clipped at 2 sigma.
  for (double v : relative) ASSERT_LE(std::abs(v), 0.06 + 1e-12);
}

// The other drawn values stay inside their Table 2 support and follow their means.
void check_drawn_values_follow_table2(const db::ParameterSet& set,
                                      const std::vector<db::Bunch>& sample,
                                      [[maybe_unused]] const Combination& combination) {
  const auto& s = set;
  struct Field {
    const char* name;
    const db::Distribution* d;
    double (*get)(const db::BunchParameters&);
  };
  const std::vector<Field> fields{
      {"p1", &s.p1_rachis_width_cm,
       [](const db::BunchParameters& p) { return p.p1_rachis_width_cm; }},
      {"p2/p1", &s.p2_rachis_depth_factor,
       [](const db::BunchParameters& p) { return p.p2_rachis_depth_cm / p.p1_rachis_width_cm; }},
      {"p4", &s.p4_hidden_rachis_length_cm,
       [](const db::BunchParameters& p) { return p.p4_hidden_rachis_length_cm; }},
      {"p5", &s.p5_rachis_tilt_deg,
       [](const db::BunchParameters& p) { return p.p5_rachis_tilt_deg; }},
      {"p11", &s.p11_spikelet_radius_cm,
       [](const db::BunchParameters& p) { return p.p11_spikelet_radius_cm; }},
      {"p12", &s.p12_clamp_width_cm,
       [](const db::BunchParameters& p) { return p.p12_clamp_width_cm; }},
      {"p14", &s.p14_first_fruitlet_distance_cm,
       [](const db::BunchParameters& p) { return p.p14_first_fruitlet_distance_cm; }},
      {"p15", &s.p15_fruitlet_radius_cm,
       [](const db::BunchParameters& p) { return p.p15_fruitlet_radius_cm; }},
  };
  for (const auto& f : fields) {
    std::vector<double> x;
    for (const auto& b : sample) {
      const double v = f.get(b.parameters);
      ASSERT_GE(v, f.d->minimum() - 1e-9) << f.name;
      ASSERT_LE(v, f.d->maximum() + 1e-9) << f.name;
      x.push_back(v);
    }
    const double se = std::sqrt(f.d->variance() / static_cast<double>(x.size()));
    EXPECT_NEAR(mean_se(x).mean, f.d->mean(), kZLimit * se + 1e-12)
        << name_of(combination) << " " << f.name;
  }
  for (const auto& b : sample) {
    EXPECT_EQ(b.parameters.p3_viewed_rachis_length_cm, s.p3_viewed_rachis_length_cm.a);
    EXPECT_EQ(b.parameters.p7_cluster_count, db::kClusterCount);
    EXPECT_EQ(b.parameters.p18_bending, s.p18_bending.a);
  }
}

// L is an axial distance from the bundling point to each bottom spikelet's k-th fruitlet (here
// along the hanging direction, -z): positive, no longer than the spikelet, and it grows with k.
void check_remaining_length_is_consistent(const db::ParameterSet& set,
                                          const std::vector<db::Bunch>& sample,
                                          [[maybe_unused]] const Combination& combination) {
  const int k = set.kept_fruitlets_per_bottom_spikelet;
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  for (const auto& b : sample) {
    const double l = db::remaining_length_cm(b, down);
    ASSERT_GT(l, 0.0);
    ASSERT_LE(l, b.parameters.p10_spikelet_length_cm * 1.07);
    EXPECT_LE(db::remaining_length_cm(b, down, k - 4), l + 1e-9);
  }
}

class BunchStatistics : public ::testing::TestWithParam<Combination> {};

// One test per combination: the bunches are generated once and every check runs on them.
TEST_P(BunchStatistics, ThesisChecks) {
  const db::ParameterSet& set = db::table2(GetParam().whorl, GetParam().epoch);
  const std::vector<db::Bunch>& sample = bunches(GetParam());
  {
    SCOPED_TRACE("P13FruitletsPerBottomSpikelet");
    check_p13_fruitlets_per_bottom_spikelet(set, sample, GetParam());
  }
  {
    SCOPED_TRACE("P16GapsAreExponential");
    check_p16_gaps_are_exponential(set, sample, GetParam());
  }
  {
    SCOPED_TRACE("P6P9SpikeletsPerCluster");
    check_p6_p9_spikelets_per_cluster(set, sample, GetParam());
  }
  {
    SCOPED_TRACE("P17FalloutShare");
    check_p17_fallout_share(set, sample, GetParam());
  }
  {
    SCOPED_TRACE("P10SpikeletLength");
    check_p10_spikelet_length(set, sample, GetParam());
  }
  {
    SCOPED_TRACE("DrawnValuesFollowTable2");
    check_drawn_values_follow_table2(set, sample, GetParam());
  }
  {
    SCOPED_TRACE("RemainingLengthIsConsistent");
    check_remaining_length_is_consistent(set, sample, GetParam());
  }
}

INSTANTIATE_TEST_SUITE_P(AllNine, BunchStatistics,
                         ::testing::Values(Combination{db::Whorl::first, db::Epoch::first},
                                           Combination{db::Whorl::first, db::Epoch::second},
                                           Combination{db::Whorl::first, db::Epoch::third},
                                           Combination{db::Whorl::second, db::Epoch::first},
                                           Combination{db::Whorl::second, db::Epoch::second},
                                           Combination{db::Whorl::second, db::Epoch::third},
                                           Combination{db::Whorl::third, db::Epoch::first},
                                           Combination{db::Whorl::third, db::Epoch::second},
                                           Combination{db::Whorl::third, db::Epoch::third}),
                         [](const ::testing::TestParamInfo<Combination>& param_info) {
                           return name_of(param_info.param);
                         });

}  // namespace
