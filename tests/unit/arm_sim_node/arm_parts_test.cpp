// arm-sim's logic parts: task book, SafetyStop latch, control schedule, owned clock, scoring
// inputs.
#include "arm_parts.hpp"

#include <gtest/gtest.h>

#include <cstring>

using namespace datethin;
using namespace datethin::armsim;

TEST(TaskBook, ANewerRevisionReplacesTheTaskInfoInItsQueuePlace) {
  TaskBook book;
  track(book, {1, 1});
  track(book, {2, 1});
  TaskInfo newer{1, 2};
  newer.remaining_length_cm = 41.5;
  track(book, newer);
  EXPECT_EQ(book.open_ids(), (std::vector<std::uint64_t>{1, 2}));
  ASSERT_NE(book.payload(1), nullptr);
  EXPECT_EQ(book.payload(1)->revision, 2U);
  EXPECT_EQ(book.payload(1)->remaining_length_cm, 41.5);
  EXPECT_EQ(book.newest(1), 2U);
}

TEST(SafetyLatch, AnySourceHoldsAndEachSourceResumesItsOwn) {
  SafetyLatch latch;
  EXPECT_FALSE(latch.holding());
  latch.apply("operator", datethin_SAFETY_HOLD, "person near");
  latch.apply("watchdog", datethin_SAFETY_HOLD, "deadline");
  latch.apply("operator", datethin_SAFETY_RESUME, "");
  EXPECT_TRUE(latch.holding());
  EXPECT_EQ(latch.why(), "watchdog: deadline");
  latch.apply("watchdog", datethin_SAFETY_RESUME, "");
  EXPECT_FALSE(latch.holding());
  latch.apply("operator", datethin_SAFETY_EMERGENCY_STOP, "button");
  EXPECT_TRUE(latch.emergency());
  latch.apply("watchdog", datethin_SAFETY_RESUME, "");
  EXPECT_TRUE(latch.emergency());  // only the stopping source clears it
  latch.apply("operator", datethin_SAFETY_RESUME, "");
  EXPECT_FALSE(latch.emergency());
}

TEST(StepSchedule, StepsDueAtTheFixedPeriodAndSkipsBeyondTheCatchUpBound) {
  StepSchedule s(10, 5);
  EXPECT_EQ(s.due(100), 1);  // starts at the first call
  s.advance();
  EXPECT_EQ(s.due(105), 0);
  EXPECT_EQ(s.due(125), 2);
  s.advance();
  s.advance();
  EXPECT_EQ(s.next_ns(), 130);
  EXPECT_EQ(s.due(1000), 5);
  EXPECT_GT(s.last_skipped(), 0);
  EXPECT_EQ(s.skipped(), static_cast<std::uint64_t>(s.last_skipped()));
  for (int i = 0; i < 5; ++i) s.advance();
  EXPECT_EQ(s.due(1000), 0);
}

TEST(OwnedTimeline, RunsAtTheRateFactorAndSlipsWithoutGoingBack) {
  OwnedTimeline t(1'000'000, 0, 10.0);
  EXPECT_EQ(t.sim_at(0), 1'000'000);
  EXPECT_EQ(t.sim_at(100), 1'001'000);
  t.slip(500);
  EXPECT_EQ(t.sim_at(100), 1'000'500);
}

TEST(Scoring, CutDirectionFromTheTrueBundlingPointToTheGoal) {
  TruthSummary truth;
  truth.bundling_point_m = {0.8, 0.0, 1.5};
  truth.true_remaining_length_cm = 15.0;
  truth.target_fruits_left = 1;
  truth.bottom_cluster_fruitlets_m = {{0.8, 0.0, 1.40}, {0.8, 0.0, 1.30}};
  const robot::CutGeometry g = cut_geometry(truth, {0.8, 0.0, 1.35});
  EXPECT_LT((g.cut_direction - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  const robot::CutScore score = robot::score_cut({0.8, 0.0, 1.35}, {0.8, 0.0, 1.35}, g);
  EXPECT_NEAR(score.achieved_length_m, 0.15, 1e-12);
  EXPECT_EQ(score.fruitlets_left, 1);
}

TEST(Scoring, ThrowLandsWithTheTasksFlightModel) {
  // Horizontal release at 1.226 m height at 1 m/s: the ballistic ball falls for 0.5 s.
  const robot::ReleaseState release{{0.0, 0.0, 9.81 / 8.0}, {1.0, 0.0, 0.0}};
  TaskInfo task;
  task.kind = datethin_TASK_THROWING;
  task.throw_angle_deg = 45.0;
  task.throw_radius_m = 0.5;
  task.flight_model = datethin_FLIGHT_BALLISTIC;
  const auto ballistic = throw_landing(task, release);
  ASSERT_TRUE(ballistic.has_value());
  EXPECT_NEAR(ballistic->radius_m, 0.5, 1e-12);
  EXPECT_NEAR(ballistic->angle_deg, 0.0, 1e-12);
  // The adapted model slows a sideways, short throw and adds drag: it lands shorter.
  task.flight_model = datethin_FLIGHT_ADAPTED;
  const auto adapted = throw_landing(task, release);
  ASSERT_TRUE(adapted.has_value());
  EXPECT_LT(adapted->radius_m, 0.5 * 0.56);
  EXPECT_EQ(adapted->position_m, robot::adapted_landing(release, 45.0, 0.5)->position_m);
  // An out-of-range raw enum value falls back to ballistic.
  std::uint32_t raw = 7;
  std::memcpy(&task.flight_model, &raw, sizeof raw);
  EXPECT_EQ(flight_model(task.flight_model), robot::FlightModel::ballistic);
  EXPECT_FALSE(throw_landing(task, {{0.0, 0.0, -1.0}, {0.0, 0.0, -1.0}}).has_value());
}
