// Faults (issue 9, item 4; label `faults`): the six services run through the launcher from the
// shipped compose file on a leased loopback domain, a small mixed batch goes through them with
// arm-sim on a 20x clock, and one service's process is killed with SIGKILL in the middle of the
// batch. The launcher restarts it by its restart policy; then every bunch id must end in exactly
// one TaskOutcome (DONE, or refused/failed with a stage and a reason: none missing, none twice),
// the launcher must have logged the restart, and every recording file must open and read.
// docs/services.md, "Faults and restarts", says what each service does after a restart.
#include "chain.hpp"
#include "recorded.hpp"

#include "datethin/dds/fields.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>

#include <unistd.h>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

constexpr int kBunches = 10;
// Outcomes seen before the kill: the batch is under way, most of it still to come.
constexpr std::size_t kOutcomesBeforeKill = 3;

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size()))
    ++n;
  return n;
}

// The pid the launcher last reported for `service` ("started NAME (pid N)"), if any.
std::optional<pid_t> launched_pid(const std::string& launcher_out, const std::string& service) {
  const std::regex started("started " + service + R"( \(pid (\d+)\))");
  std::optional<pid_t> pid;
  for (auto it = std::sregex_iterator(launcher_out.begin(), launcher_out.end(), started);
       it != std::sregex_iterator(); ++it) {
    pid = static_cast<pid_t>(std::stol((*it)[1]));
  }
  return pid;
}

// The parent pid from /proc/PID/stat: the victim must be a child of this test's launcher.
pid_t parent_of(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream rest(text.substr(close + 2));
  char state = 0;
  pid_t ppid = -1;
  rest >> state >> ppid;
  return ppid;
}

struct Outcome {
  datethin_TaskStatus status;
  datethin_Stage stage;
  std::string reason;
};

// Runs the batch, kills `victim` once kOutcomesBeforeKill outcomes have arrived, and checks as
// described above.
void kill_one_service_mid_batch(const std::string& victim) {
  DomainLease lease;
  ChainRun run = prepare_chain("datethin-fault-tests-" + victim, lease.id());
  ASSERT_FALSE(::testing::Test::HasFailure());
  run.bunches = kBunches;
  const std::string generator_args =
      "--count " + std::to_string(run.bunches) + " --mix --seed " + std::to_string(run.seed) +
      " --rate 0.25 --width 640 --height 480 --wait-matched 2 --outcome-timeout 300 --config " +
      run.generator_json.string();
  Process launcher(bin_path("datethin-launch"),
                   {"--exit-with", "bunch-generator", "--max-restarts", "2", "--extra",
                    "recorder=--out " + run.db.string(), "--extra",
                    "meta-mapper=--models " + run.models.string(), "--extra",
                    "arm-sim=--rate-factor 20", "--extra", "bunch-generator=" + generator_args},
                   lease.id());
  const std::string outcome_line = "bunch-generator | ";
  const auto outcomes_logged = [&] {
    const std::string out = launcher.stdout_text();
    std::size_t n = 0;
    std::istringstream lines(out);
    for (std::string line; std::getline(lines, line);) {
      if (line.starts_with(outcome_line) && line.find("\"outcome\" bunch_id=") != std::string::npos)
        ++n;
    }
    return n;
  };
  ASSERT_TRUE(wait_until([&] { return outcomes_logged() >= kOutcomesBeforeKill; }, 60s))
      << "the batch did not get under way\n"
      << launcher.stdout_text();
  const auto pid = launched_pid(launcher.stdout_text(), victim);
  ASSERT_TRUE(pid.has_value()) << "the launcher did not report " << victim << "'s pid\n"
                               << launcher.stdout_text();
  ASSERT_EQ(parent_of(*pid), launcher.pid())
      << victim << " pid " << *pid << " is not this test's launcher's child";
  ASSERT_EQ(::kill(*pid, SIGKILL), 0) << victim << " pid " << *pid;
  std::printf("fault: killed %s (pid %d) after %zu outcomes\n", victim.c_str(),
              static_cast<int>(*pid), outcomes_logged());

  const auto ended = launcher.wait_for_exit(120s);
  const std::string log = launcher.stdout_text();
  ASSERT_TRUE(ended.has_value()) << "the stack did not finish the batch\n" << log;
  EXPECT_TRUE(ended->exited && ended->code == 0)
      << "the generator's exit code (3: outcomes missing)\n"
      << log;
  EXPECT_THAT(log, testing::HasSubstr(victim + " killed by signal 9"));
  EXPECT_THAT(log, testing::HasSubstr("restarting " + victim + " in "));
  EXPECT_EQ(count_of(log, "started " + victim + " (pid "), 2U) << "started once, restarted once\n"
                                                               << log;

  // Every recording file (the restarted recorder starts run.1.db beside run.db) opens and reads.
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(run.dir)) {
    const auto name = entry.path().filename().string();
    if (name.starts_with("run.") && name.ends_with(".db")) files.push_back(entry.path());
  }
  ASSERT_FALSE(files.empty()) << "no recording in " << run.dir;
  if (victim == "recorder") {
    EXPECT_EQ(files.size(), 2U) << "the restarted recorder writes a second file";
  }
  // One outcome is one sample: the same one recorded twice (a restarted recorder gets the
  // transient-local history again) has the same producer, instance and sequence number.
  std::map<std::uint64_t, std::map<std::tuple<std::string, std::string, std::uint64_t>, Outcome>>
      outcomes;
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    std::string info;
    const auto st =
        run_to_end(bin_path("recorder"), {"info", file.string()}, lease.id(), 30s, &info);
    EXPECT_TRUE(st.exited && st.code == 0) << info;
    for_each_recorded(file, [&](const std::string& topic, const void* p) {
      if (topic != "TaskOutcome") return;
      const auto& o = *static_cast<const datethin_TaskOutcome*>(p);
      outcomes[o.task_id]
              [{std::string(dds::get_string(o.header.producer)),
                std::string(dds::get_string(o.header.instance)), o.header.sequence_number}] = {
                  o.status, o.stage, std::string(dds::get_string(o.reason))};
    });
  }
  int done = 0;
  for (std::uint64_t id = 1; id <= static_cast<std::uint64_t>(run.bunches); ++id) {
    SCOPED_TRACE("bunch " + std::to_string(id));
    const auto it = outcomes.find(id);
    ASSERT_NE(it, outcomes.end()) << "no TaskOutcome: the bunch disappeared\n" << log;
    ASSERT_EQ(it->second.size(), 1U) << "more than one TaskOutcome";
    const Outcome& o = it->second.begin()->second;
    if (o.status == datethin_STATUS_DONE) {
      ++done;
      continue;
    }
    std::printf("fault: bunch %llu %s at %s: %s\n", static_cast<unsigned long long>(id),
                std::string(dds::enum_name(o.status)).c_str(),
                std::string(dds::enum_name(o.stage)).c_str(), o.reason.c_str());
    EXPECT_NE(o.stage, datethin_STAGE_UNKNOWN);
    EXPECT_FALSE(o.reason.empty()) << dds::enum_name(o.status);
  }
  std::printf(
      "fault: %s killed: %d of %d bunches DONE; bunches offered again %zu, writers lost %zu, back "
      "%zu\n",
      victim.c_str(), done, run.bunches, count_of(log, "\"bunch offered again\""),
      count_of(log, "\"writer lost\""), count_of(log, "\"writer back\""));
  if (!::testing::Test::HasFailure()) fs::remove_all(run.dir);
}

}  // namespace

TEST(Faults, SensorFusionKilledMidBatch) {
  kill_one_service_mid_batch("sensor-fusion");
}
TEST(Faults, MetaMapperKilledMidBatch) {
  kill_one_service_mid_batch("meta-mapper");
}
TEST(Faults, TdmpPlannerKilledMidBatch) {
  kill_one_service_mid_batch("tdmp-planner");
}
TEST(Faults, ArmSimKilledMidBatch) {
  kill_one_service_mid_batch("arm-sim");
}
TEST(Faults, RecorderKilledMidBatch) {
  kill_one_service_mid_batch("recorder");
}
TEST(Faults, BunchGeneratorKilledMidBatch) {
  kill_one_service_mid_batch("bunch-generator");
}
