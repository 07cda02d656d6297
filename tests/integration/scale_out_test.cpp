// Scale-out (docs/services.md): the whole chain through datethin-launch with 1 and with 3
// instances of sensor-fusion, meta-mapper, tdmp-planner and arm-sim. Every bunch ends in exactly
// one TaskOutcome, and every task is handled by exactly one instance of each stage: all its
// TaskParameters come from one fusion instance, its MetaParameters from one mapper, its
// Trajectory from one planner, and the arm that ends it is the one that planner addresses.
#include "datethin/test_support/temp_dir.hpp"
#include "process.hpp"
#include "recorded.hpp"

#include "datethin/dds/raw.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <unistd.h>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

struct PerTask {
  std::set<std::string> fusion, mapper, planner, addressed_arm;
  std::vector<std::pair<datethin_TaskStatus, std::string>> outcomes;  // status, arm_id
};

std::string text(const char* field) {
  return std::string(field);
}

std::map<std::uint64_t, PerTask> read_tasks(const fs::path& db, std::set<std::uint64_t>& bunches) {
  std::map<std::uint64_t, PerTask> tasks;
  for_each_recorded(db, [&](const std::string& topic, const void* p) {
    if (topic == "BunchTruth") {
      bunches.insert(static_cast<const datethin_BunchTruth*>(p)->bunch_id);
    } else if (topic == "TaskParameters") {
      const auto& t = *static_cast<const datethin_TaskParameters*>(p);
      tasks[t.task_id].fusion.insert(text(t.header.instance));
    } else if (topic == "MetaParameters") {
      const auto& m = *static_cast<const datethin_MetaParameters*>(p);
      tasks[m.task_id].mapper.insert(text(m.header.instance));
    } else if (topic == "Trajectory") {
      const auto& t = *static_cast<const datethin_Trajectory*>(p);
      tasks[t.task_id].planner.insert(text(t.header.instance));
      tasks[t.task_id].addressed_arm.insert(text(t.arm_id));
    } else if (topic == "TaskOutcome") {
      const auto& o = *static_cast<const datethin_TaskOutcome*>(p);
      tasks[o.task_id].outcomes.emplace_back(o.status, text(o.arm_id));
    }
  });
  return tasks;
}

void run_scaled(int instances) {
  DomainLease lease;
  datethin::test_support::TempDir temp("datethin-scale-out-" + std::to_string(instances));
  const fs::path& dir = temp.path();
  const fs::path db = dir / "run.db";
  std::ofstream(dir / "generator.json")
      << R"({"camera_x_m": -0.5})";  // the main job's camera place
  const int bunches = 15;
  const std::string n = std::to_string(instances);
  // The first arm owns the clock (20x); the others follow it.
  const std::string clock_owner = instances == 1 ? "arm-sim" : "arm-sim-1";
  // The generator starts when every sensor-fusion instance and the recorder listen (CameraFrame is
  // volatile).
  const std::string generator_args =
      "--count " + std::to_string(bunches) + " --mix --seed 9 --rate " +
      std::to_string(0.4 * instances) + " --width 640 --height 480 --wait-matched " +
      std::to_string(instances + 1) + " --outcome-timeout 600 --config " +
      (dir / "generator.json").string();
  std::vector<std::string> args = {
      "--scale",     n,
      "--exit-with", "bunch-generator",
      "--extra",     "recorder=--out " + db.string(),
      "--extra",     "meta-mapper=--models " + std::string(DATETHIN_SOURCE_DIR) + "/models",
      "--extra",     clock_owner + "=--rate-factor 20",
      "--extra",     "bunch-generator=" + generator_args};
  Process launcher(bin_path("datethin-launch"), args, lease.id());
  const auto ended = launcher.wait_for_exit(110s);
  ASSERT_TRUE(ended.has_value()) << "the batch did not finish\n"
                                 << launcher.stdout_text().substr(0, 20000);
  EXPECT_TRUE(ended->exited && ended->code == 0) << "launcher exit " << ended->code << "\n"
                                                 << launcher.stdout_text().substr(0, 20000);

  std::set<std::uint64_t> truth;
  const auto tasks = read_tasks(db, truth);
  ASSERT_EQ(truth.size(), static_cast<std::size_t>(bunches));
  std::set<std::string> fusions, mappers, planners, arms;
  int done = 0;
  for (const std::uint64_t id : truth) {
    const auto it = tasks.find(id);
    ASSERT_NE(it, tasks.end()) << "bunch " << id << " left no trace";
    const PerTask& t = it->second;
    ASSERT_EQ(t.outcomes.size(), 1U) << "bunch " << id << ": exactly one TaskOutcome";
    EXPECT_LE(t.fusion.size(), 1U) << "bunch " << id << " perceived by two fusion instances";
    EXPECT_LE(t.mapper.size(), 1U) << "bunch " << id << " mapped by two mapper instances";
    EXPECT_LE(t.planner.size(), 1U) << "bunch " << id << " planned by two planner instances";
    fusions.insert(t.fusion.begin(), t.fusion.end());
    mappers.insert(t.mapper.begin(), t.mapper.end());
    planners.insert(t.planner.begin(), t.planner.end());
    if (t.outcomes.front().first == datethin_STATUS_DONE) {
      ++done;
      const std::string& arm = t.outcomes.front().second;
      arms.insert(arm);
      if (instances > 1) {
        ASSERT_EQ(t.addressed_arm.size(), 1U);
        EXPECT_EQ(*t.addressed_arm.begin(), arm)
            << "bunch " << id << " run by an arm its planner did not address";
        // Planner K addresses arm K.
        EXPECT_EQ(t.planner.begin()->back(), arm.back()) << *t.planner.begin() << " -> " << arm;
      }
    }
  }
  EXPECT_GT(done, 0) << "no bunch was cut";
  if (instances > 1) {
    // The work is shared: with 15 tasks over 3 partitions every instance gets some.
    EXPECT_EQ(fusions.size(), static_cast<std::size_t>(instances));
    EXPECT_EQ(mappers.size(), static_cast<std::size_t>(instances));
    EXPECT_GE(planners.size(), 2U);
  }
  temp.keep_if_failed();
}

}  // namespace

TEST(ScaleOut, OneInstanceOfEachStageHandlesEveryTaskOnce) {
  run_scaled(1);
}
TEST(ScaleOut, ThreeInstancesOfEachStageShareTheTasksWithNoneTwiceAndNoneLost) {
  run_scaled(3);
}
