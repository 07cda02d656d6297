#include "datethin/bunch/parameter_table.hpp"

#include <cmath>

namespace datethin::bunch {
namespace {

using D = Distribution;

constexpr std::array<double, kClusterCount> kP8{0.0, 0.4, 0.6};
constexpr std::array<double, kClusterCount> kP9{0.5, 0.3, 0.2};

// One row per combination, whorl-major. Columns follow Table 2 top to bottom. Cells that are blank
// in the thesis carry the value of the filled cell above them (p6, p10 per whorl; p17, p18 per
// epoch; p2, p3, p7, p8, p9, p11, p14, p16 for all nine).
constexpr std::array<ParameterSet, 9> kTable{{
    // whorl 1
    {Whorl::first,
     Epoch::first,
     D::uniform(2, 3),
     D::uniform(0.56, 0.76),
     D::constant(20),
     D::triangular(20, 25, 30),
     D::uniform(0, 10),
     D::triangular(80, 85, 100),
     D::constant(3),
     kP8,
     kP9,
     D::triangular(75, 80, 100),
     D::uniform(2, 2.5),
     D::triangular(25, 27, 35),
     D::uniform(60, 70),
     D::triangular(20, 27, 45),
     D::triangular(1, 1.2, 1.5),
     D::exponential(1.3),
     D::bernoulli(0.16),
     D::constant(0),
     12},
    {Whorl::first,
     Epoch::second,
     D::uniform(2, 3),
     D::uniform(0.56, 0.76),
     D::constant(20),
     D::triangular(22, 25, 32),
     D::uniform(10, 20),
     D::triangular(80, 85, 100),
     D::constant(3),
     kP8,
     kP9,
     D::triangular(75, 80, 100),
     D::uniform(2, 2.5),
     D::triangular(35, 40, 45),
     D::uniform(40, 50),
     D::triangular(20, 27, 45),
     D::triangular(1.5, 1.8, 2),
     D::exponential(1.3),
     D::bernoulli(0.30),
     D::constant(0.2),
     12},
    {Whorl::first,
     Epoch::third,
     D::uniform(3, 4),
     D::uniform(0.56, 0.76),
     D::constant(20),
     D::triangular(29, 35, 40),
     D::uniform(15, 30),
     D::triangular(80, 85, 100),
     D::constant(3),
     kP8,
     kP9,
     D::triangular(75, 80, 100),
     D::uniform(2, 2.5),
     D::triangular(70, 80, 100),
     D::uniform(25, 35),
     D::triangular(20, 27, 45),
     D::triangular(1.8, 1.8, 2.5),
     D::exponential(1.3),
     D::bernoulli(0.60),
     D::constant(0.2),
     12},
    // whorl 2
    {Whorl::second,
     Epoch::first,
     D::uniform(3, 4),
     D::uniform(0.56, 0.76),
     D::constant(20),
     D::triangular(17, 19, 25),
     D::uniform(10, 17),
     D::triangular(50, 70, 80),
     D::constant(3),
     kP8,
     kP9,
     D::triangular(65, 79, 89),
     D::uniform(2, 2.5),
     D::triangular(20, 24, 30),
     D::uniform(50, 60),
     D::triangular(20, 27, 45),
     D::triangular(0.9, 1.1, 1.2),
     D::exponential(1.3),
     D::bernoulli(0.16),
     D::constant(0),
     16},
    {Whorl::second,
     Epoch::second,
     D::uniform(3, 4),
     D::uniform(0.56, 0.76),
     D::constant(20),
     D::triangular(15, 23, 30),
     D::uniform(15, 25),
     D::triangular(50, 70, 80),
     D::constant(3),
     kP8,
     kP9,
     D::triangular(65, 79, 89),
     D::uniform(2, 2.5),
     D::triangular(30, 35, 40),
     D::uniform(30, 40),
     D::triangular(20, 27, 45),
     D::triangular(1, 1.2, 1.5),
     D::exponential(1.3),
     D::bernoulli(0.30),
     D::constant(0.2),
     16},
    {Whorl::second,
     Epoch::third,
     D::uniform(4, 5),
     D::uniform(0.56, 0.76),
     D::constant(20),
     D::triangular(25, 32, 37),
     D::uniform(45, 60),
     D::triangular(50, 70, 80),
     D::constant(3),
     kP8,
     kP9,
     D::triangular(65, 79, 89),
     D::uniform(2, 2.5),
     D::triangular(50, 70, 90),
     D::uniform(17, 25),
     D::triangular(20, 27, 45),
     D::triangular(1.5, 1.8, 2),
     D::exponential(1.3),
     D::bernoulli(0.60),
     D::constant(0.2),
     16},
    // whorl 3
    {Whorl::third,
     Epoch::first,
     D::uniform(4, 5),
     D::uniform(0.56, 0.76),
     D::constant(20),
     D::triangular(10, 13, 15),
     D::uniform(10, 20),
     D::triangular(50, 60, 65),
     D::constant(3),
     kP8,
     kP9,
     D::triangular(50, 60, 65),
     D::uniform(2, 2.5),
     D::triangular(20, 21, 24),
     D::uniform(35, 45),
     D::triangular(20, 27, 45),
     D::triangular(0.7, 0.8, 0.9),
     D::exponential(1.3),
     D::bernoulli(0.16),
     D::constant(0),
     18},
    {Whorl::third,
     Epoch::second,
     D::uniform(4, 5),
     D::uniform(0.56, 0.76),
     D::constant(20),
     D::triangular(14, 20, 24),
     D::uniform(30, 40),
     D::triangular(50, 60, 65),
     D::constant(3),
     kP8,
     kP9,
     D::triangular(50, 60, 65),
     D::uniform(2, 2.5),
     D::triangular(24, 30, 35),
     D::uniform(25, 35),
     D::triangular(20, 27, 45),
     D::triangular(0.9, 1.1, 1.2),
     D::exponential(1.3),
     D::bernoulli(0.30),
     D::constant(0.2),
     18},
    {Whorl::third,
     Epoch::third,
     D::uniform(5, 6),
     D::uniform(0.56, 0.76),
     D::constant(20),
     D::triangular(22, 25, 30),
     D::uniform(60, 90),
     D::triangular(50, 60, 65),
     D::constant(3),
     kP8,
     kP9,
     D::triangular(50, 60, 65),
     D::uniform(2, 2.5),
     D::triangular(50, 70, 85),
     D::uniform(12, 22),
     D::triangular(20, 27, 45),
     D::triangular(1, 1.2, 1.5),
     D::exponential(1.3),
     D::bernoulli(0.60),
     D::constant(0.2),
     18},
}};

constexpr std::size_t index_of(Whorl whorl, Epoch epoch) {
  return static_cast<std::size_t>((static_cast<int>(whorl) - 1) * 3 +
                                  (static_cast<int>(epoch) - 1));
}

// The table is indexed by position; make sure each row sits where its labels say.
constexpr bool rows_in_order() {
  for (int w = 1; w <= 3; ++w) {
    for (int e = 1; e <= 3; ++e) {
      const auto& row = kTable[index_of(static_cast<Whorl>(w), static_cast<Epoch>(e))];
      if (static_cast<int>(row.whorl) != w || static_cast<int>(row.epoch) != e) return false;
    }
  }
  return true;
}
static_assert(rows_in_order(), "Table 2 rows out of order");

}  // namespace

int kept_fruitlets_rule(const ParameterSet& set) {
  const double bottom_spikelets = set.p9_cluster_share[0] * set.p6_spikelet_count.mean();
  return static_cast<int>(
      std::lround(kHarvestTargetFruits / (bottom_spikelets * kSurvivalAfterThinning)));
}

const ParameterSet& table2(Whorl whorl, Epoch epoch) {
  return kTable[index_of(whorl, epoch)];
}

const std::array<ParameterSet, 9>& table2_all() {
  return kTable;
}

std::string_view to_string(Whorl whorl) {
  switch (whorl) {
    case Whorl::first:
      return "1st whorl";
    case Whorl::second:
      return "2nd whorl";
    case Whorl::third:
      return "3rd whorl";
  }
  return "unknown whorl";
}

std::string_view to_string(Epoch epoch) {
  switch (epoch) {
    case Epoch::first:
      return "1st epoch";
    case Epoch::second:
      return "2nd epoch";
    case Epoch::third:
      return "3rd epoch";
  }
  return "unknown epoch";
}

std::optional<Whorl> whorl_from_int(int value) {
  if (value < 1 || value > 3) return std::nullopt;
  return static_cast<Whorl>(value);
}

std::optional<Epoch> epoch_from_int(int value) {
  if (value < 1 || value > 3) return std::nullopt;
  return static_cast<Epoch>(value);
}

}  // namespace datethin::bunch
