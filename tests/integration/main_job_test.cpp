// The whole chain on real topics: the six services (recorder, sensor-fusion, meta-mapper,
// tdmp-planner, arm-sim on a 20x SimClock, bunch-generator) on a leased loopback domain push a
// small mixed batch end to end; kit/chain.hpp checks that every bunch id ends in exactly one
// TaskOutcome and that the outcomes agree with the offline library path for the same seed. The
// same check runs with the services split over network namespaces in tests/netns.
#include "chain.hpp"
#include "process.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace datethin::testkit;
using namespace std::chrono_literals;

TEST(MainJobChain, EveryBunchEndsOnceAndOutcomesAgreeWithTheOfflineLibraryPath) {
  DomainLease lease;
  const ChainRun run = prepare_chain("datethin-main-job-tests", lease.id());
  ASSERT_FALSE(HasFailure());
  ASSERT_NO_FATAL_FAILURE(run_chain(run));
  check_chain(run);
}

// The product's point (issue 19): with the shipped models, the chain's cuts land nearer the true
// remaining length than cutting every bunch at its model's training mean (the fixed-length
// predictor MetaParameters carry), scored by datethin-report from the recording over the batch.
TEST(MainJobChain, WithTheShippedModelsTheChainCutsCloserThanAFixedLength) {
  DomainLease lease;
  ChainRun run = prepare_chain("datethin-main-job-shipped", lease.id());
  ASSERT_FALSE(HasFailure());
  run.models = source_path("models");
  run.bunches = 16;
  run.seed = 23;
  ASSERT_NO_FATAL_FAILURE(run_chain(run));
  const auto report = run.dir / "report";
  std::string err;
  const auto r = run_to_end(bin_path("datethin-report"),
                            {run.db.string(), "--out", report.string(), "--no-plots"}, std::nullopt,
                            120s, nullptr, &err);
  ASSERT_TRUE(r.exited && r.code == 0) << err;
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(report / "summary.json"));
  const nlohmann::json* overall = nullptr;
  for (const auto& row : summary.at("accuracy")) {
    if (row.at("whorl") == 0) overall = &row;
  }
  ASSERT_NE(overall, nullptr) << summary.dump(2);
  ASSERT_GE(overall->at("cuts").get<int>(), run.bunches * 3 / 4) << summary.dump(2);
  const double chain = overall->at("chain_msae_L").get<double>();
  const double fixed = overall->at("fixed_length_msae_L").get<double>();
  std::printf("chain with the shipped models: MSAE(L) %.2f %% over %d cuts, fixed length %.2f %%\n",
              100.0 * chain, overall->at("cuts").get<int>(), 100.0 * fixed);
  EXPECT_LT(chain, fixed);
  if (!HasFailure()) std::filesystem::remove_all(run.dir);
}
