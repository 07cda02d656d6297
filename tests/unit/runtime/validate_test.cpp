#include "datethin/runtime/validate.hpp"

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
  EXPECT_NE(v.refusal()->reason().find("fruitlet_load is not finite"), std::string::npos);
}

TEST(Validator, RangeAndSizes) {
  EXPECT_NE(Validator().in_range("a", 5, 0, 1).refusal()->reason().find("outside [0, 1]"),
            std::string::npos);
  EXPECT_NE(Validator().size_equals("pixels", 10, 12).refusal()->reason().find("expected 12"),
            std::string::npos);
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
