// Ten times the nominal frame rate (DESIGN.md 6: nominal 10 frames/s), the short version: the
// whole stack gets 100 bunches per wall second (a camera frame and a sonar reading each) for four
// seconds. Every bunch ends in exactly one TaskOutcome (DONE, or refused with a stage and a reason,
// e.g. "arm busy" once arm-sim's queue is full), and every frame the generator published is in the
// recording, dropped by the recorder's bounded queue, or counted as lost before it. The 60-second
// version with resident memory is bench/load/ten_times_nominal.sh.
#include "datethin/test_support/temp_dir.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "recorded.hpp"

#include "datethin/dds/fields.hpp"
#include "datethin/recording/recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

TEST(Load, TenTimesTheNominalFrameRateEndsEveryBunchOnceAndAccountsForEveryFrame) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ten times the nominal rate needs the optimised build: the -O0 sanitizer stack "
                  "keeps up with "
                  "a fraction of it and the bunches time out";
#endif
  constexpr int kBunches = 400;
  constexpr double kRateFactor = 20.0;
  constexpr double kFramesPerWallSecond = 100.0;
  DomainLease domain;
  datethin::test_support::TempDir temp("datethin-load");
  const fs::path& dir = temp.path();
  const fs::path db = dir / "run.db";
  const fs::path generator_json = dir / "generator.json";
  std::ofstream(generator_json) << R"({"camera_x_m": -0.5})";  // the main job's camera place

  Process recorder(bin_path("recorder"), {"record", "--out", db.string()}, domain.id());
  Process fusion(bin_path("sensor-fusion"), {}, domain.id());
  Process mapper(bin_path("meta-mapper"), {"--models", source_path("models")}, domain.id());
  Process planner(bin_path("tdmp-planner"), {}, domain.id());
  Process arm(bin_path("arm-sim"),
              {"--instance", "arm-1", "--rate-factor", std::to_string(kRateFactor)}, domain.id());
  Process generator(
      bin_path("bunch-generator"),
      {"--count", std::to_string(kBunches), "--mix", "--seed", "3", "--rate",
       std::to_string(kFramesPerWallSecond / kRateFactor), "--width", "640", "--height", "480",
       "--wait-matched", "2", "--outcome-timeout", "180", "--config", generator_json.string()},
      domain.id());
  const auto generated = generator.wait_for_exit(180s);
  ASSERT_TRUE(generated.has_value()) << "bunch-generator did not finish\n"
                                     << generator.stderr_text();
  EXPECT_TRUE(generated->exited && generated->code == 0) << generator.stderr_text();
  for (auto* p : {&arm, &planner, &mapper, &fusion, &recorder}) {
    EXPECT_TRUE(p->running()) << "a service ended under load\n" << p->stderr_text();
    const auto stopped = p->stop();
    EXPECT_TRUE(stopped.exited && stopped.code == 0) << p->stderr_text();
  }

  std::map<std::uint64_t, int> outcomes;
  std::map<std::string, int> not_done;
  std::uint64_t frames_published = 0;
  for_each_recorded(db, [&](const std::string& topic, const void* sample) {
    if (topic == "TaskOutcome") {
      const auto& o = *static_cast<const datethin_TaskOutcome*>(sample);
      ++outcomes[o.task_id];
      if (o.status != datethin_STATUS_DONE) {
        EXPECT_NE(o.stage, datethin_STAGE_UNKNOWN) << "task " << o.task_id;
        EXPECT_FALSE(dds::get_string(o.reason).empty()) << "task " << o.task_id;
        const std::string reason(dds::get_string(o.reason));
        ++not_done[std::string(dds::enum_name(o.stage)) + ": " +
                   reason.substr(0, reason.find(':'))];
      }
    } else if (topic == "ServiceStatus") {
      const auto& s = *static_cast<const datethin_ServiceStatus*>(sample);
      if (dds::get_string(s.service) == "bunch-generator") {
        frames_published = std::max(frames_published, counter(s, "frames.published"));
      }
    }
  });
  for (std::uint64_t id = 1; id <= kBunches; ++id) {
    EXPECT_EQ(outcomes[id], 1) << "bunch " << id << ": TaskOutcomes recorded";
  }
  for (const auto& [why, n] : not_done) std::printf("load: %4d %s\n", n, why.c_str());

  // Every frame published is in the recording, or was dropped by the recorder's bounded queue
  // (the disk behind), or is counted lost before it (DDS, or a gap in the generator's sequence
  // numbers: a full history overwrote it before the recorder took it).
  const recording::Reader file(db.string());
  std::uint64_t frames_recorded = 0, frames_queue_full = 0, frames_lost = 0;
  for (const auto& t : file.topics()) {
    if (t.name != "CameraFrame") continue;
    frames_recorded = t.count;
    frames_queue_full = t.stats.dropped;
    frames_lost = t.stats.dds_lost;
  }
  std::printf(
      "load: %llu frames published, %llu recorded, %llu dropped by the recorder's queue, %llu "
      "counted lost "
      "before it\n",
      static_cast<unsigned long long>(frames_published),
      static_cast<unsigned long long>(frames_recorded),
      static_cast<unsigned long long>(frames_queue_full),
      static_cast<unsigned long long>(frames_lost));
  EXPECT_GE(frames_published, static_cast<std::uint64_t>(kBunches));
  EXPECT_EQ(frames_recorded + frames_queue_full + frames_lost, frames_published);
  temp.keep_if_failed();
}
