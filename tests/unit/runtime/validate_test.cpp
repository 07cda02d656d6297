#include "datethin/runtime/validate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

using datethin::runtime::Validator;

TEST(Validator, AcceptsGoodValues) {
  Validator v;
  v.finite("x", 1.0)
      .in_range("angle_deg", 45.0, -90.0, 90.0)
      .positive("range_m", 0.5)
      .size_equals("bytes", 12, 12);
  EXPECT_TRUE(v.ok());
}

TEST(Validator, NamesTheFirstProblem) {
  Validator v;
  v.finite("fruitlet_load", std::numeric_limits<double>::quiet_NaN())
      .in_range("angle_deg", 400.0, -90.0, 90.0);
  ASSERT_FALSE(v.ok());
  EXPECT_THAT(v.refusal()->reason(), testing::HasSubstr("fruitlet_load is not finite"));
}

TEST(Validator, RangeAndSizes) {
  EXPECT_THAT(Validator().in_range("a", 5, 0, 1).refusal()->reason(),
              testing::HasSubstr("outside [0, 1]"));
  EXPECT_THAT(Validator().size_equals("pixels", 10, 12).refusal()->reason(),
              testing::HasSubstr("expected 12"));
  EXPECT_FALSE(Validator().positive("r", 0.0).ok());
  EXPECT_FALSE(Validator().in_range("r", std::numeric_limits<double>::infinity(), 0, 1).ok());
  EXPECT_FALSE(Validator().non_empty("id", "").ok());
  EXPECT_FALSE(Validator().size_at_most("w", 5, 4).ok());
}

TEST(Validator, RefusesAsItsStageWithInvalidInput) {
  using datethin::runtime::RefusalCode;
  using datethin::runtime::Stage;
  Validator v;
  const auto& shared = v.positive("r", 0.0).refusal();
  ASSERT_TRUE(shared);
  EXPECT_EQ(shared->stage(), Stage::input);
  EXPECT_EQ(shared->code(), RefusalCode::invalid_input);
  EXPECT_TRUE(shared->counter().empty());
  Validator arm(Stage::arm);
  EXPECT_EQ(arm.positive("r", 0.0).refusal()->stage(), Stage::arm);
}
