// The main job's figures on synthetic records: distributions, MSAE, reason groups, and the matching
// of samples by task id, revision and frame.
#include "chain.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

using namespace datethin::report;

namespace {

constexpr std::int64_t kMs = 1'000'000;

OutcomeRecord done(std::uint64_t id, std::int64_t wall_ms, double true_cm, double planned_cm,
                   double achieved_cm, double movement_m, long left, long target) {
  OutcomeRecord o;
  o.task_id = o.bunch_id = id;
  o.revision = 1;
  o.done = true;
  o.status = "STATUS_DONE";
  o.stage = "STAGE_ARM";
  o.true_remaining_length_cm = true_cm;
  o.planned_remaining_length_cm = planned_cm;
  o.achieved_remaining_length_cm = achieved_cm;
  o.movement_error_m = movement_m;
  o.fruits_left = left;
  o.fruits_target = target;
  o.stamp = {wall_ms * kMs, wall_ms * kMs};
  return o;
}

OutcomeRecord rejected(std::uint64_t id, std::int64_t wall_ms, const std::string& stage,
                       const std::string& reason) {
  OutcomeRecord o;
  o.task_id = o.bunch_id = id;
  o.status = "STATUS_REJECTED";
  o.stage = stage;
  o.reason = reason;
  o.stamp = {wall_ms * kMs, wall_ms * kMs};
  return o;
}

TruthRecord truth(std::uint64_t id, int whorl, int epoch, double l_cm, long target) {
  return {id, whorl, epoch, l_cm, target, {}};
}

StageRecord meta(std::uint64_t id, double fixed_length_cm) {
  return {id, 1, false, {}, fixed_length_cm};
}

// Three cuts worked by hand (MSAE = mean |true - estimate| / true):
//   task  whorl x epoch  true L  planned  achieved  fixed  fruits left / target
//   1     1 x 1          40      44       42        45     105 / 100 (5 %: on target)
//   2     1 x 1          50      50       45        45     112 / 100 (12 %: not)
//   3     2 x 3          20      18       19        25      50 / 50  (on target)
ChainBook three_cuts() {
  ChainBook book;
  book.add_truth(truth(1, 1, 1, 40.0, 100));
  book.add_truth(truth(2, 1, 1, 50.0, 100));
  book.add_truth(truth(3, 2, 3, 20.0, 50));
  book.add_outcome(done(1, 10, 40.0, 44.0, 42.0, 0.001, 105, 100));
  book.add_outcome(done(2, 20, 50.0, 50.0, 45.0, 0.001, 112, 100));
  book.add_outcome(done(3, 30, 20.0, 18.0, 19.0, 0.001, 50, 50));
  book.add_meta(meta(1, 45.0));
  book.add_meta(meta(2, 45.0));
  book.add_meta(meta(3, 25.0));
  return book;
}

const AccuracyRow& accuracy_row(const ChainSummary& s, int whorl, int epoch) {
  for (const auto& r : s.accuracy) {
    if (r.whorl == whorl && r.epoch == epoch) return r;
  }
  throw std::runtime_error("no accuracy row");
}

const LatencyRow& row(const ChainSummary& s, const std::string& prefix) {
  for (const auto& r : s.latency) {
    if (r.name.starts_with(prefix)) return r;
  }
  throw std::runtime_error("no latency row " + prefix);
}

}  // namespace

TEST(ReportDistribution, SummarisesASetWithTheProjectsQuantiles) {
  EXPECT_EQ(distribution({}).count, 0U);
  const auto d = distribution({4.0, 2.0, 6.0, 8.0});
  EXPECT_EQ(d.count, 4U);
  EXPECT_DOUBLE_EQ(d.mean, 5.0);
  EXPECT_DOUBLE_EQ(d.min, 2.0);
  EXPECT_DOUBLE_EQ(d.max, 8.0);
  EXPECT_DOUBLE_EQ(d.p50, 5.0);
  EXPECT_DOUBLE_EQ(d.p99, 7.94);
}

TEST(ReportMsae, IsTheMeanOfAbsoluteErrorsScaledByTheTruth) {
  const std::vector<double> truth{10.0, 20.0, -5.0};
  const std::vector<double> estimate{11.0, 18.0, -5.5};
  // (0.1 + 0.1 + 0.1) / 3
  EXPECT_NEAR(mean_scaled_absolute_error(truth, estimate), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(mean_scaled_absolute_error(truth, truth), 0.0);
  EXPECT_THROW((void)mean_scaled_absolute_error(std::vector<double>{0.0}, std::vector<double>{1.0}),
               std::domain_error);
  EXPECT_THROW((void)mean_scaled_absolute_error(std::vector<double>{1.0}, std::vector<double>{}),
               std::invalid_argument);
  EXPECT_THROW((void)mean_scaled_absolute_error(std::vector<double>{}, std::vector<double>{}),
               std::invalid_argument);
}

TEST(ReportReasons, NumbersFallIntoOneGroup) {
  EXPECT_EQ(reason_pattern("no spikelets found in the frame (12 spikelet pixels)"),
            "no spikelets found in the frame (# spikelet pixels)");
  EXPECT_EQ(reason_pattern("goal 1.25 m out of reach, task 17."), "goal # m out of reach, task #.");
  EXPECT_EQ(reason_pattern("no model for thinning whorl 2 epoch 3"),
            reason_pattern("no model for thinning whorl 1 epoch 1"));
}

TEST(ReportChain, CountsCompletedRejectedMissingAndDuplicates) {
  ChainBook book;
  for (std::uint64_t id = 1; id <= 5; ++id) book.add_truth(truth(id, 1, 1, 40.0, 100));
  book.add_outcome(done(1, 100, 40.0, 41.0, 42.0, 0.001, 100, 100));
  book.add_outcome(rejected(2, 110, "STAGE_MAPPER", "no model for thinning whorl 2 epoch 1"));
  book.add_outcome(rejected(3, 120, "STAGE_MAPPER", "no model for thinning whorl 3 epoch 1"));
  book.add_outcome(done(4, 130, 40.0, 40.0, 40.0, 0.0, 100, 100));
  book.add_outcome(
      rejected(4, 140, "STAGE_ARM", "late second outcome"));  // a second outcome for task 4
  const ChainSummary s = book.summarize();
  EXPECT_EQ(s.bunches, 5U);
  EXPECT_EQ(s.completed, 2U);      // 1 and 4 (the first outcome of 4 decides)
  EXPECT_EQ(s.not_completed, 2U);  // 2 and 3
  EXPECT_EQ(s.missing, 1U);
  EXPECT_EQ(s.missing_ids, std::vector<std::uint64_t>{5});
  EXPECT_EQ(s.duplicates, 1U);
  EXPECT_EQ(s.duplicate_ids, std::vector<std::uint64_t>{4});
  ASSERT_EQ(s.rejections.size(), 1U);  // both "no model" reasons are one group
  EXPECT_EQ(s.rejections[0].count, 2U);
  EXPECT_EQ(s.rejections[0].stage, "STAGE_MAPPER");
}

TEST(ReportChain, MatchesStagesByTaskRevisionAndFrame) {
  ChainBook book;
  book.add_truth(truth(7, 1, 1, 40.0, 100));
  // Two frames of bunch 7; revision 1 from frame 1, revision 2 from frame 2.
  book.add_frame({"cam", 1, 7, {1000 * kMs, 0}});
  book.add_frame({"cam", 2, 7, {1100 * kMs, 0}});
  book.add_frame({"other", 1, 8, {0, 0}});  // another camera's frame 1 must not match
  book.add_parameters({7, 1, "cam", 1, {1010 * kMs, 0}});
  book.add_parameters({7, 2, "cam", 2, {1130 * kMs, 0}});
  book.add_meta({7, 1, false, {1012 * kMs, 0}});
  book.add_meta({7, 2, false, {1135 * kMs, 0}});
  book.add_trajectory({7, 1, false, {1020 * kMs, 0}});
  book.add_trajectory({7, 2, true, {1150 * kMs, 0}});
  book.add_outcome(done(7, 3150, 40.0, 40.0, 40.0, 0.0, 100, 100));
  const ChainSummary s = book.summarize();
  EXPECT_EQ(row(s, "fusion").samples_ms, (std::vector<double>{10.0, 30.0}));
  EXPECT_EQ(row(s, "mapper").samples_ms, (std::vector<double>{2.0, 5.0}));
  EXPECT_EQ(row(s, "planner").samples_ms, (std::vector<double>{8.0, 15.0}));
  EXPECT_EQ(row(s, "frame to plan").samples_ms, (std::vector<double>{20.0, 50.0}));
  // The outcome's revision (1) is the trajectory the arm ran.
  EXPECT_EQ(row(s, "arm").samples_ms, (std::vector<double>{2130.0}));
  // From the bunch's first frame.
  EXPECT_EQ(row(s, "end to end").samples_ms, (std::vector<double>{2150.0}));
  EXPECT_EQ(s.replanned, 1U);
  EXPECT_EQ(s.revisions, 2U);
  EXPECT_NEAR(s.wall_span_s, 3.15,
              1e-9);  // first frame (wall 0 of the other camera) to the outcome
}

TEST(ReportChain, ArmLatencyFallsBackToTheNewestTrajectoryOfTheTask) {
  ChainBook book;
  book.add_trajectory({5, 1, false, {100 * kMs, 0}});
  book.add_trajectory({5, 3, true, {200 * kMs, 0}});
  book.add_trajectory({6, 1, false, {900 * kMs, 0}});  // another task, must not be taken
  auto o = done(5, 1200, 40.0, 40.0, 40.0, 0.0, 1, 1);
  o.revision = 9;  // no trajectory with this revision
  book.add_outcome(o);
  const ChainSummary s = book.summarize();
  EXPECT_EQ(row(s, "arm").samples_ms, (std::vector<double>{1000.0}));
}

TEST(ReportChain, AccuracyAgainstBunchTruth) {
  ChainBook book;
  book.add_truth(truth(1, 1, 1, 40.0, 100));
  book.add_truth(truth(2, 1, 1, 60.0, 120));
  book.add_truth(truth(3, 2, 1, 30.0, 80));
  book.add_truth(truth(4, 2, 1, 30.0, 80));
  // The outcome's own true L is ignored in favour of BunchTruth (here deliberately wrong).
  book.add_outcome(done(1, 10, 99.0, 44.0, 44.0, 0.002, 104, 100));  // +10 %
  book.add_outcome(done(2, 20, 99.0, 54.0, 57.0, 0.001, 118, 120));  // -5 %
  book.add_outcome(done(3, 30, 99.0, 30.0, 33.0, 0.003, 80, 80));    // +10 %
  auto unscored = done(4, 40, 0.0, 30.0, 0.0, 0.001, -1, -1);        // no BunchTruth at the arm
  book.add_outcome(unscored);
  const ChainSummary s = book.summarize();
  ASSERT_EQ(s.scored.size(), 3U);
  ASSERT_TRUE(s.chain_msae.has_value());
  EXPECT_NEAR(*s.chain_msae, (0.10 + 0.05 + 0.10) / 3.0, 1e-12);
  EXPECT_NEAR(*s.mapping_msae, (0.10 + 0.10 + 0.0) / 3.0, 1e-12);
  // Execution: achieved against planned (44 vs 44, 57 vs 54, 33 vs 30).
  EXPECT_NEAR(*s.execution_msae, (0.0 + 3.0 / 54.0 + 0.1) / 3.0, 1e-12);
  // Trivial: whorl 1 mean 50 -> |40-50|/40 and |60-50|/60; whorl 2 (only task 3 scored) mean 30 ->
  // 0.
  EXPECT_NEAR(*s.trivial_msae, (0.25 + 10.0 / 60.0 + 0.0) / 3.0, 1e-12);
  EXPECT_NEAR(s.length_error_cm.mean, (4.0 - 3.0 + 3.0) / 3.0, 1e-12);
  EXPECT_NEAR(s.movement_error_mm.max, 3.0, 1e-12);
  EXPECT_NEAR(s.fruits_left_mean, (104.0 + 118.0 + 80.0) / 3.0, 1e-12);
  EXPECT_NEAR(s.fruits_target_mean, 100.0, 1e-12);
  EXPECT_NEAR(s.fruits_exact_fraction, 1.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.fruit_error.max, 4.0);
  EXPECT_DOUBLE_EQ(s.fruit_error.min, -2.0);
}

TEST(ReportChain, FormatsASummaryWithoutScoredCuts) {
  ChainBook book;
  book.add_outcome(
      rejected(1, 10, "STAGE_FUSION", "no SonarReading for bunch 1 after waiting 1.000000 s"));
  const ChainSummary s = book.summarize();
  EXPECT_EQ(s.bunches, 1U);  // no truth: the outcomes' task ids
  const std::string text = format_summary(s);
  EXPECT_THAT(text, testing::HasSubstr("1 not completed"));
  EXPECT_THAT(text, testing::HasSubstr("no SonarReading for bunch # after waiting # s"));
  EXPECT_THAT(text, testing::HasSubstr("no scored cuts"));
  EXPECT_FALSE(s.chain_msae.has_value());
  EXPECT_TRUE(s.to_json()["chain_msae_L"].is_null());
}

TEST(ReportAccuracy, OneRowPerWhorlAndEpochThenAllInOrder) {
  const ChainSummary s = three_cuts().summarize();
  ASSERT_EQ(s.accuracy.size(), 3U);
  EXPECT_EQ(std::pair(s.accuracy[0].whorl, s.accuracy[0].epoch), std::pair(1, 1));
  EXPECT_EQ(std::pair(s.accuracy[1].whorl, s.accuracy[1].epoch), std::pair(2, 3));
  EXPECT_EQ(std::pair(s.accuracy[2].whorl, s.accuracy[2].epoch), std::pair(0, 0));
  EXPECT_EQ(s.accuracy[0].cuts, 2U);
  EXPECT_EQ(s.accuracy[2].cuts, 3U);
}

TEST(ReportAccuracy, ChainMappingAndFixedLengthPerCombination) {
  const ChainSummary s = three_cuts().summarize();  // the row is a reference into it
  const AccuracyRow& r = accuracy_row(s, 1, 1);
  EXPECT_NEAR(*r.chain_msae, (2.0 / 40 + 5.0 / 50) / 2, 1e-12);
  EXPECT_NEAR(*r.mapping_msae, (4.0 / 40 + 0.0) / 2, 1e-12);
  EXPECT_NEAR(*r.fixed_length_msae, (5.0 / 40 + 5.0 / 50) / 2, 1e-12);
}

TEST(ReportAccuracy, ChainMappingAndFixedLengthOverall) {
  const ChainSummary s = three_cuts().summarize();
  const AccuracyRow& r = accuracy_row(s, 0, 0);
  EXPECT_NEAR(*r.chain_msae, (2.0 / 40 + 5.0 / 50 + 1.0 / 20) / 3, 1e-12);
  EXPECT_NEAR(*r.mapping_msae, (4.0 / 40 + 0.0 + 2.0 / 20) / 3, 1e-12);
  EXPECT_NEAR(*r.fixed_length_msae, (5.0 / 40 + 5.0 / 50 + 5.0 / 20) / 3, 1e-12);
  EXPECT_EQ(s.chain_msae, r.chain_msae);
}

TEST(ReportAccuracy, ShareOfCutsWithFruitsLeftWithinTenPercentOfTheTarget) {
  const ChainSummary s = three_cuts().summarize();
  EXPECT_DOUBLE_EQ(accuracy_row(s, 1, 1).fruits_on_target_fraction, 0.5);
  EXPECT_DOUBLE_EQ(accuracy_row(s, 2, 3).fruits_on_target_fraction, 1.0);
  EXPECT_DOUBLE_EQ(accuracy_row(s, 0, 0).fruits_on_target_fraction, 2.0 / 3.0);
}

TEST(ReportAccuracy, TenPercentOffTheTargetStillCounts) {
  ChainBook book;
  book.add_truth(truth(1, 1, 1, 40.0, 100));
  book.add_truth(truth(2, 1, 1, 40.0, 100));
  book.add_outcome(done(1, 10, 40.0, 40.0, 40.0, 0.001, 90, 100));   // exactly 10 % under
  book.add_outcome(done(2, 20, 40.0, 40.0, 40.0, 0.001, 111, 100));  // 11 % over
  EXPECT_DOUBLE_EQ(accuracy_row(book.summarize(), 0, 0).fruits_on_target_fraction, 0.5);
}

TEST(ReportAccuracy, NoFixedLengthWhenACutHasNoMetaParameters) {
  ChainBook book = three_cuts();
  book.add_truth(truth(4, 2, 3, 20.0, 50));
  book.add_outcome(done(4, 40, 20.0, 20.0, 20.0, 0.001, 50, 50));
  const ChainSummary s = book.summarize();
  EXPECT_FALSE(accuracy_row(s, 2, 3).fixed_length_msae.has_value());
  EXPECT_TRUE(accuracy_row(s, 1, 1).fixed_length_msae.has_value());
}

TEST(ReportAccuracy, TheSummaryPrintsARowPerCombination) {
  const std::string text = format_summary(three_cuts().summarize());
  // whorl 2 epoch 3: chain 5.0 %, mapping 10.0 %, fixed 25.0 %, all its fruits on target.
  EXPECT_THAT(text,
              ::testing::ContainsRegex("whorl 2 epoch 3 +1 +5\\.0 % +10\\.0 % +25\\.0 % +100 %"));
  EXPECT_THAT(text, ::testing::ContainsRegex("all +3 "));
}

TEST(ReportAccuracy, TheSummaryJsonCarriesTheRows) {
  const auto j = three_cuts().summarize().to_json();
  ASSERT_EQ(j["accuracy"].size(), 3U);
  EXPECT_NEAR(j["accuracy"][1]["fixed_length_msae_L"].get<double>(), 0.25, 1e-12);
}

TEST(ReportRefusals, GroupedByStageAndReasonWithoutItsNumbers) {
  ChainBook book;
  book.add_outcome(rejected(1, 10, "STAGE_MAPPER", "no model for thinning whorl 2 epoch 1"));
  book.add_outcome(rejected(2, 20, "STAGE_MAPPER", "no model for thinning whorl 3 epoch 2"));
  book.add_outcome(rejected(3, 30, "STAGE_PLANNER", "no model for thinning whorl 3 epoch 2"));
  const ChainSummary s = book.summarize();
  ASSERT_EQ(s.rejections.size(), 2U);
  EXPECT_EQ(s.rejections[0].count, 2U);
  EXPECT_EQ(s.rejections[0].stage, "STAGE_MAPPER");
  EXPECT_THAT(format_summary(s),
              ::testing::HasSubstr(
                  "2 STATUS_REJECTED at STAGE_MAPPER: no model for thinning whorl # epoch #"));
}
