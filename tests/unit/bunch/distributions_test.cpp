#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "datethin/bunch/distribution.hpp"
#include "datethin/bunch/random.hpp"
#include "datethin/bunch/trig.hpp"

namespace db = datethin::bunch;

TEST(Engine, Mt19937_64IsTheStandardSequence) {
  // [rand.predef]: the 10000th output of a default-constructed std::mt19937_64.
  db::Engine engine;
  engine.discard(9999);
  EXPECT_EQ(engine(), 9981545732273789042ULL);
}

TEST(Distributions, Uniform01InUnitInterval) {
  db::Engine engine(3);
  for (int i = 0; i < 100000; ++i) {
    const double u = db::uniform01(engine);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
}

// Sample mean and variance of each kind against the closed forms; tolerance 5 standard errors.
void check_moments(const db::Distribution& d, int n = 200000) {
  db::Engine engine(12345);
  double sum = 0.0;
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = d.sample(engine);
    ASSERT_GE(x, d.minimum()) << d.to_string();
    ASSERT_LE(x, d.maximum()) << d.to_string();
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  const double se = std::sqrt(d.variance() / n);
  EXPECT_NEAR(mean, d.mean(), 5.0 * se + 1e-12) << d.to_string();
  // Variance of the sample variance ~ 2 sigma^4 / n for these light-tailed laws (exponential: 8
  // sigma^4 / n).
  EXPECT_NEAR(var, d.variance(), 5.0 * std::sqrt(8.0 / n) * d.variance() + 1e-12) << d.to_string();
}

TEST(Distributions, MomentsMatchClosedForms) {
  check_moments(db::Distribution::uniform(2, 3));
  check_moments(db::Distribution::triangular(80, 85, 100));
  check_moments(db::Distribution::triangular(1.8, 1.8, 2.5));  // mode at the minimum
  check_moments(db::Distribution::triangular(10, 15, 15));     // mode at the maximum
  check_moments(db::Distribution::bernoulli(0.16));
  check_moments(db::Distribution::exponential(1.3));
  check_moments(db::Distribution::constant(20));
}

TEST(Distributions, TriangularModeIsDensest) {
  // Histogram of Triang(0, 2, 10): the bin holding the mode is the fullest.
  db::Engine engine(5);
  std::vector<int> bins(10, 0);
  for (int i = 0; i < 100000; ++i)
    ++bins[static_cast<std::size_t>(db::triangular(engine, 0, 2, 10))];
  for (std::size_t b = 0; b < bins.size(); ++b) {
    // Bin [2, 3) holds 0.1875 of the mass, more than any other unit bin.
    if (b != 2) {
      EXPECT_LT(bins[b], bins[2]);
    }
  }
}

TEST(Distributions, ExponentialMemorylessTail) {
  db::Engine engine(9);
  const int n = 200000;
  int above_mean = 0;
  for (int i = 0; i < n; ++i) above_mean += db::exponential(engine, 1.3) > 1.0 / 1.3 ? 1 : 0;
  const double p = std::exp(-1.0);
  EXPECT_NEAR(static_cast<double>(above_mean) / n, p, 5.0 * std::sqrt(p * (1 - p) / n));
}

TEST(Distributions, ClippedNormalStaysWithinTwoSigma) {
  db::Engine engine(11);
  double sum = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double z = db::clipped_normal(engine, 0.5);
    ASSERT_LE(std::abs(z), 1.0);
    sum += z;
  }
  EXPECT_NEAR(sum / 100000, 0.0, 5.0 * 0.5 / std::sqrt(100000.0));
}

TEST(Distributions, ConstantConsumesNoEngineOutput) {
  db::Engine a(1);
  db::Engine b(1);
  (void)db::Distribution::constant(3).sample(a);
  EXPECT_EQ(a(), b());
}

TEST(Trig, SinCosTurnsMatchesTheCLibraryEverywhere) {
  // Dense over the first turns, every quadrant boundary, negative angles and the large phases the
  // fruitlet spiral reaches (arc / pitch up to a few hundred turns).
  double worst = 0.0;
  for (int i = -40000; i <= 40000; ++i) {
    for (const double scale : {1.0 / 8192.0, 1.0 / 97.0, 0.013}) {
      const double turns = i * scale;
      const auto [s, c] = db::sin_cos_turns(turns);
      const double rad = turns * 2.0 * M_PI;
      worst = std::max({worst, std::abs(s - std::sin(rad)), std::abs(c - std::cos(rad))});
    }
  }
  // std::sin of turns * 2 pi carries the rounding of that product (about 1e-13 at 500 turns);
  // sin_cos_turns reduces in turns first, so it is the more exact of the two.
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(db::sin_cos_turns(0.0).first, 0.0);
  EXPECT_EQ(db::sin_cos_turns(0.0).second, 1.0);
  EXPECT_EQ(db::sin_cos_turns(0.25).first, 1.0);
  EXPECT_EQ(db::sin_cos_turns(-0.5).second, -1.0);
  const auto [s8, c8] = db::sin_cos_turns(1.0 / 8.0);
  EXPECT_NEAR(s8, std::sqrt(0.5), 2e-16);
  EXPECT_NEAR(c8, std::sqrt(0.5), 2e-16);
  EXPECT_NEAR(s8 * s8 + c8 * c8, 1.0, 4e-16);
}
