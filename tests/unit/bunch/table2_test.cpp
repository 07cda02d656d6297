#include <gtest/gtest.h>

#include "datethin/bunch/parameter_table.hpp"

namespace db = datethin::bunch;

namespace {
bool same(const db::Distribution& x, const db::Distribution& y) {
  return x.kind == y.kind && x.a == y.a && x.b == y.b && x.c == y.c;
}
}  // namespace

TEST(Table2, NineCombinationsInOrder) {
  const auto& all = db::table2_all();
  ASSERT_EQ(all.size(), 9U);
  for (int w = 1; w <= 3; ++w) {
    for (int e = 1; e <= 3; ++e) {
      const auto& row = db::table2(*db::whorl_from_int(w), *db::epoch_from_int(e));
      EXPECT_EQ(static_cast<int>(row.whorl), w);
      EXPECT_EQ(static_cast<int>(row.epoch), e);
    }
  }
  EXPECT_FALSE(db::whorl_from_int(0).has_value());
  EXPECT_FALSE(db::epoch_from_int(4).has_value());
}

TEST(Table2, BlanksRepeatTheFilledCellAbove) {
  // DESIGN 4.0: p6, p10 vary by whorl only; p17, p18 by epoch only; the rest are shared by all
  // nine.
  const auto& ref = db::table2(db::Whorl::first, db::Epoch::first);
  for (const auto& row : db::table2_all()) {
    const auto& same_whorl = db::table2(row.whorl, db::Epoch::first);
    const auto& same_epoch = db::table2(db::Whorl::first, row.epoch);
    EXPECT_TRUE(same(row.p6_spikelet_count, same_whorl.p6_spikelet_count));
    EXPECT_TRUE(same(row.p10_spikelet_length_cm, same_whorl.p10_spikelet_length_cm));
    EXPECT_TRUE(same(row.p17_fallout_probability, same_epoch.p17_fallout_probability));
    EXPECT_TRUE(same(row.p18_bending, same_epoch.p18_bending));
    for (const auto field :
         {&db::ParameterSet::p2_rachis_depth_factor, &db::ParameterSet::p3_viewed_rachis_length_cm,
          &db::ParameterSet::p7_cluster_count, &db::ParameterSet::p11_spikelet_radius_cm,
          &db::ParameterSet::p14_first_fruitlet_distance_cm,
          &db::ParameterSet::p16_fruitlet_gap_per_cm}) {
      EXPECT_TRUE(same(row.*field, ref.*field));
    }
    EXPECT_EQ(row.p8_cluster_offset_fraction, ref.p8_cluster_offset_fraction);
    EXPECT_EQ(row.p9_cluster_share, ref.p9_cluster_share);
  }
}

TEST(Table2, ThesisValuesSpotChecks) {
  const auto& w1e1 = db::table2(db::Whorl::first, db::Epoch::first);
  EXPECT_TRUE(same(w1e1.p4_hidden_rachis_length_cm, db::Distribution::triangular(20, 25, 30)));
  EXPECT_TRUE(same(w1e1.p13_fruitlets_per_bottom_spikelet, db::Distribution::uniform(60, 70)));
  EXPECT_TRUE(same(w1e1.p17_fallout_probability, db::Distribution::bernoulli(0.16)));
  const auto& w3e3 = db::table2(db::Whorl::third, db::Epoch::third);
  EXPECT_TRUE(same(w3e3.p5_rachis_tilt_deg, db::Distribution::uniform(60, 90)));
  EXPECT_TRUE(same(w3e3.p12_clamp_width_cm, db::Distribution::triangular(50, 70, 85)));
  EXPECT_TRUE(same(w3e3.p1_rachis_width_cm, db::Distribution::uniform(5, 6)));
  const auto& w2e3 = db::table2(db::Whorl::second, db::Epoch::third);
  EXPECT_TRUE(same(w2e3.p15_fruitlet_radius_cm, db::Distribution::triangular(1.5, 1.8, 2)));
  EXPECT_TRUE(same(w2e3.p13_fruitlets_per_bottom_spikelet, db::Distribution::uniform(17, 25)));
  EXPECT_TRUE(same(w2e3.p18_bending, db::Distribution::constant(0.2)));
}

TEST(Table2, KeptFruitletsFollowTheHarvestRule) {
  // 12 for 1st/1st is the thesis's; the others must come from the same rule.
  EXPECT_EQ(db::table2(db::Whorl::first, db::Epoch::first).kept_fruitlets_per_bottom_spikelet, 12);
  for (const auto& row : db::table2_all()) {
    EXPECT_EQ(row.kept_fruitlets_per_bottom_spikelet, db::kept_fruitlets_rule(row))
        << db::to_string(row.whorl) << " " << db::to_string(row.epoch);
  }
}
