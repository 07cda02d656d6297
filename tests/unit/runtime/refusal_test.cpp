#include "datethin/runtime/refusal.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>

namespace {

using datethin::runtime::Refusal;
using datethin::runtime::RefusalCode;
using datethin::runtime::RefusedAccess;
using datethin::runtime::Result;
using datethin::runtime::Stage;

Result<int> half(int n) {
  if (n % 2 != 0) return Refusal(Stage::planner, RefusalCode::invalid_input, "odd");
  return n / 2;
}

TEST(Refusal, CarriesStageCodeReasonAndCounter) {
  const Refusal r(Stage::arm, RefusalCode::stale_sample, "stale RESUME", "safety.stale_resume");
  EXPECT_EQ(r.stage(), Stage::arm);
  EXPECT_EQ(r.code(), RefusalCode::stale_sample);
  EXPECT_EQ(r.reason(), "stale RESUME");
  EXPECT_EQ(r.counter(), "safety.stale_resume");
}

TEST(Refusal, RevisionCodesCountUnderTheStandardCounters) {
  EXPECT_EQ(Refusal(Stage::mapper, RefusalCode::stale_revision, "s").counter(), "stale_revisions");
  EXPECT_EQ(Refusal(Stage::mapper, RefusalCode::duplicate_revision, "d").counter(),
            "duplicate_revisions");
  EXPECT_TRUE(Refusal(Stage::mapper, RefusalCode::task_ended, "e").counter().empty());
  EXPECT_TRUE(Refusal(Stage::mapper, RefusalCode::invalid_input, "i").counter().empty());
  // A carried counter names where the stage counts it.
  EXPECT_EQ(Refusal(Stage::fusion, RefusalCode::stale_revision, "s", "stale_frames").counter(),
            "stale_frames");
}

TEST(Refusal, WithReasonKeepsTheRest) {
  const Refusal r(Stage::motion, RefusalCode::unsafe_path, "path leaves the workspace", "c");
  const Refusal told = r.with_reason("task 7: " + r.reason());
  EXPECT_EQ(told.reason(), "task 7: path leaves the workspace");
  EXPECT_EQ(told.stage(), Stage::motion);
  EXPECT_EQ(told.code(), RefusalCode::unsafe_path);
  EXPECT_EQ(told.counter(), "c");
  EXPECT_EQ(r.reason(), "path leaves the workspace");
}

TEST(Result, HoldsAValue) {
  Result<int> r = half(8);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(static_cast<bool>(r));
  EXPECT_EQ(*r, 4);
  EXPECT_EQ(r.value(), 4);
  *r = 5;
  EXPECT_EQ(r.value(), 5);
}

TEST(Result, HoldsARefusal) {
  const Result<int> r = half(3);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r);
  EXPECT_EQ(r.refusal().reason(), "odd");
  EXPECT_EQ(r.refusal().stage(), Stage::planner);
  EXPECT_THROW((void)r.value(), RefusedAccess);
}

TEST(Result, ArrowAndMoveOnlyValues) {
  struct Plan {
    std::string name;
    std::unique_ptr<int> data;
  };
  Result<Plan> r = Plan{"approach", std::make_unique<int>(3)};
  EXPECT_EQ(r->name, "approach");
  const Plan taken = std::move(r).value();
  EXPECT_EQ(*taken.data, 3);
}

// Checks without a value: nullopt when passed.
std::optional<Refusal> check_positive(double x) {
  if (x > 0.0) return std::nullopt;
  return Refusal(Stage::input, RefusalCode::invalid_input, "x must be > 0");
}

TEST(Result, ChecksReturnAnOptionalRefusal) {
  EXPECT_FALSE(check_positive(1.0));
  const auto refused = check_positive(-1.0);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->reason(), "x must be > 0");
}

}  // namespace
