// The bunch-generator against real topics: it publishes truth, frames and sonar per bunch, ends
// when every outcome has arrived (or names the missing ones after a timeout), is deterministic per
// seed, keeps a swaying bunch in view, writes offline datasets, and stops cleanly on SIGINT.
#include "datethin/dds/raw.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {

// Small frames and few bunches keep every test within a few seconds on two cores.
const std::vector<std::string> kSmallFrames = {"--width", "320", "--height", "240"};

std::vector<std::string> args(std::vector<std::string> specific) {
  specific.insert(specific.end(), kSmallFrames.begin(), kSmallFrames.end());
  return specific;
}

std::set<std::uint64_t> bunch_ids(const std::vector<dds::Owned<datethin_BunchTruth>>& truths) {
  std::set<std::uint64_t> ids;
  for (const auto& t : truths) ids.insert(t->bunch_id);
  return ids;
}

// What arm-sim publishes when it has scored a bunch.
void publish_outcome(const dds::Writer<datethin_TaskOutcome>& writer, std::uint64_t task_id,
                     std::uint64_t bunch_id = 0) {
  dds::Owned<datethin_TaskOutcome> outcome;
  dds::set_string(outcome->header.producer, "bunch-generator-test");
  outcome->header.wall_time_ns = runtime::wall_now_ns();
  outcome->task_id = task_id;
  outcome->bunch_id = bunch_id == 0 ? task_id : bunch_id;
  outcome->kind = datethin_TASK_THINNING;
  outcome->status = datethin_STATUS_DONE;
  outcome->stage = datethin_STAGE_ARM;
  writer.write(*outcome);
}

// Each test's files live in its own temporary directory.
class BunchGenerator : public datethin::test_support::TempDirTest {
 protected:
  // A path under it that does not exist yet.
  [[nodiscard]] std::filesystem::path temp_dir(const std::string& name) const {
    return temp_dir_ / name;
  }
};

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}

}  // namespace

TEST_F(BunchGenerator, PublishesTruthFrameAndSonarPerBunchAndExitsWhenEveryOutcomeArrived) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_BunchTruth> truth(participant);
  Probe<datethin_CameraFrame> frames(participant);
  Probe<datethin_SonarReading> sonar(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Process gen(bin_path("bunch-generator"),
              args({"--count", "3", "--rate", "20", "--seed", "7", "--wait-matched", "1",
                    "--outcome-timeout", "60"}),
              domain.id());

  const auto truths = truth.collect_n(3, 30s);
  const auto frame_samples = frames.collect_n(3, 30s);
  const auto readings = sonar.collect_n(3, 30s);
  ASSERT_EQ(truths.size(), 3u) << gen.stderr_text();
  ASSERT_EQ(frame_samples.size(), 3u) << gen.stderr_text();
  ASSERT_EQ(readings.size(), 3u) << gen.stderr_text();

  const std::set<std::uint64_t> expected{1, 2, 3};
  EXPECT_EQ(bunch_ids(truths), expected);
  std::map<std::uint64_t, std::uint64_t> frame_of_bunch;
  for (const auto& f : frame_samples) {
    EXPECT_TRUE(expected.contains(f->bunch_id));
    EXPECT_EQ(f->encoding, datethin_ENCODING_BGR8);
    EXPECT_EQ(f->width_px, 320u);
    EXPECT_EQ(f->height_px, 240u);
    // bgr8 decodes to exactly width x height x 3 bytes.
    EXPECT_EQ(f->pixels._length, 320u * 240u * 3u);
    EXPECT_GT(f->intrinsics.fx_px, 0.0);
    EXPECT_EQ(f->context.whorl, datethin_WHORL_1);
    EXPECT_EQ(f->context.epoch, datethin_EPOCH_1);
    EXPECT_EQ(dds::get_string(f->header.producer), "bunch-generator");
    // Not a blank image: a rendered bunch has many distinct colours.
    const auto pixels = dds::view(f->pixels);
    EXPECT_GT(std::set<std::uint8_t>(pixels.begin(), pixels.end()).size(), 50u);
    frame_of_bunch[f->bunch_id] = f->frame_sequence;
  }
  EXPECT_EQ(frame_of_bunch.size(), 3u);
  for (const auto& r : readings) {
    ASSERT_TRUE(frame_of_bunch.contains(r->bunch_id));
    EXPECT_EQ(r->frame_sequence, frame_of_bunch[r->bunch_id]);
    EXPECT_GT(r->range_m, 0.5);
    EXPECT_GT(r->fruitlet_load_estimate, 0.0);
    EXPECT_DOUBLE_EQ(r->fruitlet_load_error_fraction, 0.10);
  }
  for (const auto& t : truths) {
    EXPECT_EQ(t->whorl, datethin_WHORL_1);
    EXPECT_EQ(t->target_fruitlets_per_spikelet, 12u);
    EXPECT_GT(t->remaining_length_cm, 5.0);
    EXPECT_GT(t->fruitlet_load, 100u);
    EXPECT_GT(t->target_fruits_left, 0u);
    EXPECT_GT(t->bundling_point_m.x, 0.5);  // in front of the robot
    ASSERT_GT(t->spikelets._length, 10u);
    std::uint64_t fruitlets = 0;
    for (const auto& s : dds::view(t->spikelets)) fruitlets += s.fruitlets._length;
    EXPECT_EQ(fruitlets, t->fruitlet_load);
    EXPECT_DOUBLE_EQ(t->sway.amplitude_deg, 0.0);  // no --sway: a still bunch
  }

  ASSERT_TRUE(outcomes.writer().wait_for_matched(1, 20s));
  for (const std::uint64_t id : expected) publish_outcome(outcomes.writer(), id);
  const auto st = gen.wait_for_exit(20s);
  ASSERT_TRUE(st.has_value()) << gen.stderr_text();
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 0) << gen.stderr_text();
  EXPECT_THAT(gen.stderr_text(), testing::HasSubstr("all outcomes arrived"));

  // Each bunch's truth was disposed once its outcome was seen.
  std::set<std::uint64_t> disposed;
  for (const auto& s : truth.reader().take()) {
    if (s.info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED) disposed.insert(s.data->bunch_id);
  }
  EXPECT_EQ(disposed, expected);
}

TEST_F(BunchGenerator, TimesOutNamingTheMissingIdAndRefusesAMismatchedOutcome) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_BunchTruth> truth(participant);
  Probe<datethin_CameraFrame> frames(participant);
  Probe<datethin_SonarReading> sonar(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Process gen(bin_path("bunch-generator"),
              args({"--count", "2", "--rate", "20", "--first-id", "40", "--wait-matched", "1",
                    "--outcome-timeout", "2"}),
              domain.id());
  const auto truths = truth.collect_n(2, 30s);
  ASSERT_EQ(bunch_ids(truths), (std::set<std::uint64_t>{40, 41})) << gen.stderr_text();
  ASSERT_TRUE(outcomes.writer().wait_for_matched(1, 20s));
  publish_outcome(outcomes.writer(), 40);
  publish_outcome(outcomes.writer(), 41,
                  99);  // bunch_id contradicts task_id: refused, 41 stays open

  const auto st = gen.wait_for_exit(30s);
  ASSERT_TRUE(st.has_value()) << gen.stderr_text();
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 3) << gen.stderr_text();
  const std::string log = gen.stderr_text();
  EXPECT_THAT(log, testing::HasSubstr("missing_ids=41 "));
  EXPECT_THAT(log, testing::HasSubstr("rejected input"));
  EXPECT_THAT(log, testing::HasSubstr("differs from task_id 41"));
}

TEST_F(BunchGenerator, SameSeedGivesByteIdenticalTruth) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  // Everything but the time stamps, which differ between runs by nature.
  const auto run = [&](const std::string& seed) {
    Probe<datethin_BunchTruth> truth(participant);
    Probe<datethin_CameraFrame> frames(participant);
    Probe<datethin_SonarReading> sonar(participant);
    Process gen(
        bin_path("bunch-generator"),
        args({"--count", "2", "--rate", "20", "--mix", "--seed", seed, "--wait-matched", "1"}),
        domain.id());
    auto truths = truth.collect_n(2, 30s);
    EXPECT_EQ(truths.size(), 2u) << gen.stderr_text();
    std::sort(truths.begin(), truths.end(),
              [](const auto& a, const auto& b) { return a->bunch_id < b->bunch_id; });
    std::vector<std::vector<std::uint8_t>> bytes;
    for (auto& t : truths) {
      t->header.source_time_ns = t->header.wall_time_ns = 0;
      t->sway.start_time_ns = 0;
      bytes.push_back(dds::serialize(*t));
    }
    const auto st = gen.stop();
    EXPECT_EQ(st.code, 0) << gen.stderr_text();
    return bytes;
  };
  const auto first = run("42");
  const auto second = run("42");
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(first, second);
  EXPECT_NE(first[0], first[1]);  // two different bunches
  const auto other = run("43");
  ASSERT_EQ(other.size(), 2u);
  EXPECT_NE(first[0], other[0]);
}

TEST_F(BunchGenerator, SwayKeepsPublishingMovingFramesWhileTheOutcomeIsPending) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_BunchTruth> truth(participant);
  Probe<datethin_CameraFrame> frames(participant);
  Probe<datethin_SonarReading> sonar(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Process gen(bin_path("bunch-generator"),
              args({"--count", "1", "--sway", "--camera-rate", "20", "--wait-matched", "1",
                    "--outcome-timeout", "60"}),
              domain.id());
  const auto truths = truth.collect_n(1, 30s);
  ASSERT_EQ(truths.size(), 1u) << gen.stderr_text();
  EXPECT_GT(truths[0]->sway.amplitude_deg, 0.0);
  EXPECT_GT(truths[0]->sway.period_s, 0.0);
  EXPECT_GT(truths[0]->sway.pivot_m.z, truths[0]->bundling_point_m.z);  // hangs below its pivot
  const auto seen = frames.collect_n(8, 30s);
  ASSERT_GE(seen.size(), 8u) << gen.stderr_text();
  for (std::size_t i = 1; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i]->bunch_id, 1u);
    EXPECT_GT(seen[i]->frame_sequence, seen[i - 1]->frame_sequence);
    EXPECT_GT(seen[i]->header.source_time_ns, seen[i - 1]->header.source_time_ns);
  }
  // The bunch moved between the first and the last frame.
  const auto a = dds::view(seen.front()->pixels);
  const auto b = dds::view(seen.back()->pixels);
  EXPECT_FALSE(std::equal(a.begin(), a.end(), b.begin(), b.end()));
  const auto readings = sonar.collect_n(8, 10s);
  EXPECT_GE(readings.size(), 8u);

  ASSERT_TRUE(outcomes.writer().wait_for_matched(1, 20s));
  publish_outcome(outcomes.writer(), 1);
  const auto st = gen.wait_for_exit(20s);
  ASSERT_TRUE(st.has_value()) << gen.stderr_text();
  EXPECT_EQ(st->code, 0) << gen.stderr_text();
}

TEST_F(BunchGenerator, ArmCameraTakesItsPoseFromTheArmsStateAndRefusesBadStates) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_BunchTruth> truth(participant);  // --wait-matched 1 counts it too
  Probe<datethin_CameraFrame> frames(participant);
  Probe<datethin_SonarReading> sonar(participant);
  Probe<datethin_ArmState> arm(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Probe<datethin_ServiceStatus> status(participant);
  Process gen(bin_path("bunch-generator"),
              args({"--count", "1", "--camera", "arm", "--arm-id", "arm-1", "--wait-matched", "1"}),
              domain.id());
  ASSERT_TRUE(arm.writer().wait_for_matched(1, 20s)) << gen.stderr_text();

  // The tool looks along base +x like the default camera (hand-eye identity): q = (0.5, -0.5, 0.5,
  // -0.5).
  const auto state = [](const char* arm_id, double x, double y, double z) {
    datethin_ArmState s{};
    dds::set_string(s.arm_id, arm_id);
    s.tool_pose.position_m = {x, y, z};
    s.tool_pose.orientation = {0.5, -0.5, 0.5, -0.5};
    s.mode = datethin_ARM_IDLE;
    return s;
  };
  std::atomic<bool> done{false};
  std::thread publisher([&] {
    while (!done) {
      // Best-effort: sent each round, so at least one reaches the service.
      arm.writer().write(state("arm-1", 0.3, std::nan(""), 1.3));
      arm.writer().write(state("arm-2", 0.9, 0.9, 0.9));  // another arm: not ours
      arm.writer().write(state("arm-1", 0.3, 0.1, 1.3));
      std::this_thread::sleep_for(20ms);
    }
  });
  const auto seen = frames.collect_n(1, 30s);
  // The NaN state was refused (and counted) before it is safe to stop sending.
  const auto refused = status.collect(
      [](const auto& v) {
        return std::any_of(v.begin(), v.end(), [](const auto& st) { return st->rejected > 0; });
      },
      20s);
  done = true;
  publisher.join();
  ASSERT_EQ(seen.size(), 1u) << gen.stderr_text();
  ASSERT_FALSE(refused.empty()) << gen.stderr_text();
  EXPECT_THAT(std::string(dds::get_string(refused.back()->last_error)),
              testing::HasSubstr("ArmState"));
  const auto& pose = seen[0]->camera_pose;
  EXPECT_NEAR(pose.position_m.x, 0.3, 1e-9);
  EXPECT_NEAR(pose.position_m.y, 0.1, 1e-9);
  EXPECT_NEAR(pose.position_m.z, 1.3, 1e-9);
  EXPECT_NEAR(pose.orientation.w, 0.5, 1e-9);
  EXPECT_NEAR(pose.orientation.x, -0.5, 1e-9);
  EXPECT_NEAR(pose.orientation.y, 0.5, 1e-9);
  EXPECT_NEAR(pose.orientation.z, -0.5, 1e-9);

  ASSERT_TRUE(outcomes.writer().wait_for_matched(1, 20s));
  publish_outcome(outcomes.writer(), 1);
  const auto st = gen.wait_for_exit(20s);
  ASSERT_TRUE(st.has_value()) << gen.stderr_text();
  EXPECT_EQ(st->code, 0) << gen.stderr_text();
  EXPECT_THAT(gen.stderr_text(),
              testing::HasSubstr("input=ArmState reason=\"tool_pose.position_m.y is not finite\""));
}

TEST_F(BunchGenerator, DatasetWritesAWellFormedCsvDeterministicPerSeed) {
  DomainLease domain;
  const int rows = 6;
  for (const auto& [whorl, epoch] :
       std::vector<std::pair<std::string, std::string>>{{"1", "1"}, {"2", "3"}}) {
    std::vector<std::string> csv;
    for (int run = 0; run < 2; ++run) {
      const auto dir = temp_dir("dataset-w" + whorl + "e" + epoch + "-" + std::to_string(run));
      std::string err;
      const auto st = run_to_end(
          bin_path("bunch-generator"),
          {"dataset", "--whorl", whorl, "--epoch", epoch, "--count", std::to_string(rows), "--seed",
           "11", "--out", dir.string(), "--threads", run == 0 ? "1" : "2"},
          domain.id(), 60s, nullptr, &err);
      ASSERT_TRUE(st.exited);
      ASSERT_EQ(st.code, 0) << err;
      EXPECT_THAT(err, testing::HasSubstr("100%"));  // the progress bar reached the end
      csv.push_back(read_text(dir / "bunches.csv"));
    }
    EXPECT_EQ(csv[0], csv[1]) << "w" << whorl << "e" << epoch;
    const auto lines = lines_of(csv[0]);
    ASSERT_EQ(lines.size(), static_cast<std::size_t>(rows + 1));
    EXPECT_EQ(lines[0].rfind("bunch_id,seed,whorl,epoch,p1_rachis_width_cm,", 0), 0u) << lines[0];
    EXPECT_THAT(
        lines[0],
        testing::HasSubstr(",fruitlet_load,remaining_length_cm,first_fruitlet_distance_cm,target_"
                           "fruits_left,bundling_point_x_m,"
                           "bundling_point_y_m,bundling_point_z_m"));
    const auto columns = std::count(lines[0].begin(), lines[0].end(), ',');
    for (int i = 1; i <= rows; ++i) {
      const auto& row = lines[static_cast<std::size_t>(i)];
      EXPECT_EQ(std::count(row.begin(), row.end(), ','), columns) << row;
      EXPECT_EQ(row.rfind(std::to_string(i) + ",", 0), 0u) << row;  // ids from 1, in order
      EXPECT_THAT(row, testing::HasSubstr("," + whorl + "," + epoch + ","));
    }
  }
}

TEST_F(BunchGenerator, DatasetRefusesBadArgumentsWithExitTwo) {
  DomainLease domain;
  const auto dir = temp_dir("dataset-bad");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"dataset", "--whorl", "4", "--epoch", "1", "--count", "3", "--seed", "1", "--out",
        dir.string()},
       "--whorl"},
      {{"dataset", "--whorl", "1", "--epoch", "1", "--count", "3", "--seed", "1"}, "--out"},
      {{"dataset", "--whorl", "1", "--epoch", "1", "--count", "0", "--seed", "1", "--out",
        dir.string()},
       "--count"},
      {{"dataset", "--whorl", "1", "--epoch", "1", "--count", "3", "--seed", "1", "--out",
        dir.string(), "--clutter"},
       "--images"},
  };
  for (const auto& [argv, mentions] : cases) {
    std::string out, err;
    const auto st = run_to_end(bin_path("bunch-generator"), argv, domain.id(), 20s, &out, &err);
    EXPECT_TRUE(st.exited);
    EXPECT_EQ(st.code, 2) << mentions << ": " << err;
    EXPECT_THAT((out + err), testing::HasSubstr(mentions)) << out << err;
  }
  std::string out;
  const auto st =
      run_to_end(bin_path("bunch-generator"), {"dataset", "--help"}, domain.id(), 20s, &out);
  EXPECT_EQ(st.code, 0);
  for (const char* option :
       {"--whorl", "--epoch", "--count", "--seed", "--out", "--images", "--clutter", "--threads"}) {
    EXPECT_THAT(out, testing::HasSubstr(option)) << option << " missing from: " << out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "bunches.csv"));
}

TEST_F(BunchGenerator, PublishesRunningStatusAndStopsCleanlyOnSigint) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_ServiceStatus> status(participant);
  Process gen(bin_path("bunch-generator"),
              args({"--count", "2", "--instance", "gen-7", "--outcome-timeout", "600"}),
              domain.id());
  const auto running = status.collect(
      [](const auto& v) {
        return std::any_of(v.begin(), v.end(), [](const auto& s) {
          return s->state == datethin_SERVICE_RUNNING && dds::get_string(s->instance) == "gen-7";
        });
      },
      20s);
  ASSERT_FALSE(running.empty()) << gen.stderr_text();
  EXPECT_EQ(dds::get_string(running.back()->service), "bunch-generator");
  const auto st = gen.stop(5000ms);
  EXPECT_TRUE(st.exited);
  EXPECT_EQ(st.code, 0) << gen.stderr_text();
  EXPECT_LT(gen.last_stop_duration(), 2000ms);
  EXPECT_THAT(gen.stderr_text(), testing::HasSubstr("stopped before every outcome arrived"));
}

TEST_F(BunchGenerator, BadConfigNamesTheKeyAndExitsTwo) {
  DomainLease domain;
  const auto dir = temp_dir("config");
  std::filesystem::create_directories(dir);
  for (const auto& [json, mentions] : std::vector<std::pair<std::string, std::string>>{
           {R"({"sway_period_s": 0.1})", "sway_period_s"},
           {R"({"camera_id": ""})", "camera_id"},
           {R"({"sway_amplitude": 3})", "sway_amplitude"}}) {
    const auto path = dir / "gen.json";
    std::ofstream(path) << json;
    std::string err;
    const auto st =
        run_to_end(bin_path("bunch-generator"), {"--config", path.string(), "--count", "1"},
                   domain.id(), 20s, nullptr, &err);
    EXPECT_TRUE(st.exited);
    EXPECT_EQ(st.code, 2) << json << ": " << err;
    EXPECT_THAT(err, testing::HasSubstr(mentions));
  }
}
