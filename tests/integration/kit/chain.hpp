#pragma once
// The whole-chain check, shared by the topic-level test (tests/integration/main_job_test.cpp, all
// services on loopback) and the network-namespace test (tests/netns, services split over hosts):
// the six services push a small mixed batch end to end; every bunch id ends in exactly one
// TaskOutcome (DONE, or refused with a stage and a reason), and every DONE outcome agrees with the
// offline library path for the same seed: the bunch regenerated from (seed, index), its frame
// rendered again, perception and the arm's cut scoring as library calls, the learned mapping
// through its offline program (`datethin-learn predict`, as a user runs it).

#include "datethin/test_support/temp_dir.hpp"
#include "process.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace datethin::testkit {

// The batch and the files one chain run uses (under a fresh work folder per test process).
struct ChainRun {
  int bunches = 12;
  std::uint64_t seed = 5;
  int width_px = 640;
  int height_px = 480;
  std::uint32_t domain = 0;
  // The work folder (a TempDir: removed with the last copy of the run, kept when a test failed).
  std::shared_ptr<datethin::test_support::TempDir> work;
  std::filesystem::path dir;
  std::filesystem::path models;          // one kernel-regression model per whorl x epoch
  std::filesystem::path db;              // the recorder's file
  std::filesystem::path generator_json;  // the main job's camera place (scripts/run.sh)
};

// Makes the work folder (a fresh `<tmp>/<name>-XXXXXX`), trains the models and writes the configs.
// Check HasFailure() after it (model training reports with EXPECT).
ChainRun prepare_chain(const std::string& name, std::uint32_t domain);

// Where each of the six services runs (by its compose name: recorder, sensor-fusion, ...).
using Placement = std::function<LaunchOptions(const std::string& service)>;

// Starts the six services, waits for the generator to finish its batch (every outcome or its
// timeout), stops the rest and expects clean exits. Use with ASSERT_NO_FATAL_FAILURE.
void run_chain(const ChainRun& run, const Placement& placement = {});

// Reads the recording and checks it as described at the top. Use with ASSERT_NO_FATAL_FAILURE.
void check_chain(const ChainRun& run);

}  // namespace datethin::testkit
