#include "datethin/runtime/quantile.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

using datethin::runtime::quantile;

TEST(Quantile, InterpolatesBetweenClosestRanks) {
  EXPECT_DOUBLE_EQ(quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(quantile({1.0, 2.0, 3.0, 4.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({1.0, 2.0, 3.0, 4.0}, 0.9), 3.7);
  EXPECT_DOUBLE_EQ(quantile({10.0, 0.0}, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(quantile({10.0, 0.0}, 1.0), 10.0);
  std::vector<double> hundred;
  for (int i = 1; i <= 100; ++i) hundred.push_back(i);
  EXPECT_DOUBLE_EQ(quantile(hundred, 0.99), 99.01);
  EXPECT_DOUBLE_EQ(quantile({7.0}, 0.99), 7.0);
}

TEST(Quantile, RefusesEmptySetsAndBadFractions) {
  EXPECT_THROW((void)quantile({}, 0.5), std::invalid_argument);
  EXPECT_THROW((void)quantile({1.0}, 1.5), std::invalid_argument);
  EXPECT_THROW((void)quantile({1.0}, -0.1), std::invalid_argument);
}
