#pragma once
// Thesis Appendix I, Table 2: the 18 model parameters for every whorl x epoch combination.
// The numbers live in exactly one place (src/parameter_table.cpp); blanks of the printed table
// repeat the filled cell above (DESIGN 4.0).
#include <array>
#include <optional>
#include <string_view>

#include "datethin/bunch/distribution.hpp"

namespace datethin::bunch {

enum class Whorl { first = 1, second = 2, third = 3 };
enum class Epoch { first = 1, second = 2, third = 3 };

inline constexpr int kClusterCount = 3;  ///< p7, a constant in every combination
enum class Cluster { bottom = 0, middle = 1, top = 2 };

/// The Table 2 row set for one whorl x epoch combination.
struct ParameterSet {
  Whorl whorl{Whorl::first};
  Epoch epoch{Epoch::first};
  Distribution p1_rachis_width_cm;
  Distribution p2_rachis_depth_factor;  ///< p2 = factor * p1
  Distribution p3_viewed_rachis_length_cm;
  Distribution p4_hidden_rachis_length_cm;
  Distribution p5_rachis_tilt_deg;  ///< angle between rachis and tree trunk
  Distribution p6_spikelet_count;
  Distribution p7_cluster_count;
  /// p8: distance of each cluster from the top of the viewed rachis, as a fraction of p4
  /// (bottom, middle, top cluster).
  std::array<double, kClusterCount> p8_cluster_offset_fraction{};
  /// p9: share of p6 in each cluster (bottom, middle, top).
  std::array<double, kClusterCount> p9_cluster_share{};
  Distribution p10_spikelet_length_cm;
  Distribution p11_spikelet_radius_cm;
  Distribution p12_clamp_width_cm;
  Distribution p13_fruitlets_per_bottom_spikelet;  ///< outcome check, never drawn (Table 1 note b)
  Distribution p14_first_fruitlet_distance_cm;
  Distribution p15_fruitlet_radius_cm;
  Distribution p16_fruitlet_gap_per_cm;  ///< exponential gap, rate per cm (DESIGN 4.0)
  Distribution p17_fallout_probability;
  Distribution p18_bending;
  /// The fruitlet index that defines L (12 for 1st whorl / 1st epoch, thesis 3.2.4). Ours for the
  /// other eight combinations; derived by kept_fruitlets_rule() and checked against it by a test.
  int kept_fruitlets_per_bottom_spikelet{12};
};

/// Fruits wanted at harvest (thesis 3.2.4: 400-500).
inline constexpr double kHarvestTargetFruits = 450.0;
/// Share of the kept fruitlets that still falls between thinning and harvest. Calibrated on the one
/// combination the thesis gives (1st/1st: 12 kept x 44.2 bottom spikelets x 0.84 = 446 fruits) and
/// used for all nine.
inline constexpr double kSurvivalAfterThinning = 0.84;

/// The rule behind kept_fruitlets_per_bottom_spikelet: round(target / (E[bottom spikelets] *
/// survival)).
[[nodiscard]] int kept_fruitlets_rule(const ParameterSet& set);

/// Table 2 for one combination.
[[nodiscard]] const ParameterSet& table2(Whorl whorl, Epoch epoch);
/// All nine combinations, whorl-major.
[[nodiscard]] const std::array<ParameterSet, 9>& table2_all();

[[nodiscard]] std::string_view to_string(Whorl whorl);
[[nodiscard]] std::string_view to_string(Epoch epoch);
/// 1, 2, 3 -> Whorl; anything else -> nullopt.
[[nodiscard]] std::optional<Whorl> whorl_from_int(int value);
[[nodiscard]] std::optional<Epoch> epoch_from_int(int value);

}  // namespace datethin::bunch
