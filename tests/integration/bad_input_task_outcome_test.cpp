// Bad TaskOutcome samples: refused with a reason that names the problem, counted, and the next good
// sample gives the normal output (kit/bad_input.hpp).
#include "bad_input.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "task_samples.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

TEST(BadInput, TaskOutcome) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_BunchTruth> truths(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Probe<datethin_ServiceStatus> status(participant);
  Process generator(bin_path("bunch-generator"),
                    {"--count", "2", "--rate", "20", "--width", "320", "--height", "240",
                     "--outcome-timeout", "120"},
                    domain.id());
  ASSERT_TRUE(outcomes.writer().wait_for_matched(1, 20s)) << generator.stderr_text();
  ASSERT_EQ(truths.collect_n(2, 20s).size(), 2U) << generator.stderr_text();

  const auto outcome = [](std::uint64_t task_id) {
    datethin_TaskOutcome o{};
    o.header.wall_time_ns = runtime::wall_now_ns();
    o.task_id = task_id;
    o.bunch_id = task_id;
    o.kind = datethin_TASK_THINNING;
    o.status = datethin_STATUS_DONE;
    o.stage = datethin_STAGE_ARM;
    o.fruits_left = 3;
    o.fruits_target = 3;
    return o;
  };
  // Every bad outcome is for bunch 1, which is waiting: were one taken, the good one below would
  // count as a duplicate.
  using Case = BadCase<datethin_TaskOutcome>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown status", "status 9 is not a TaskStatus", [](auto& o) { set_raw(o.status, 9); }},
      {"unknown stage", "stage 42 is not a Stage", [](auto& o) { set_raw(o.stage, 42); }},
      {"unknown kind", "kind 7 is not a TaskKind", [](auto& o) { set_raw(o.kind, 7); }},
  };
  std::vector<Case> cases{
      {"task id 0", "task_id is 0", [](auto& o) { o.task_id = 0; }},
      {"another bunch's id", "bunch_id 5 differs from task_id 1", [](auto& o) { o.bunch_id = 5; }},
      {"negative duration", "duration_s = -1 is outside", [](auto& o) { o.duration_s = -1; }},
      {"negative movement error", "movement_error_m = -1 is outside",
       [](auto& o) { o.movement_error_m = -1; }},
      {"negative tracking error", "tracking_error_max_m = -1 is outside",
       [](auto& o) { o.tracking_error_max_m = -1; }},
      {"fruits left below -1", "fruits_left = -2 is outside", [](auto& o) { o.fruits_left = -2; }},
      {"fruits target below -1", "fruits_target = -5 is outside",
       [](auto& o) { o.fruits_target = -5; }},
  };
  auto base = outcome(1);
  auto numeric = non_finite_cases(base);
  cases.insert(cases.end(), numeric.begin(), numeric.end());
  const std::size_t sent = expect_each_rejected<datethin_TaskOutcome>(
      generator, "TaskOutcome", cases,
      [&](const Case& c) {
        auto o = outcome(1);
        c.spoil(o);
        outcomes.writer().write(o);
      },
      unsendable);

  // The good outcome ends bunch 1; the same again is a duplicate; one older than bunch 2 is stale.
  outcomes.writer().write(outcome(1));
  ASSERT_TRUE(wait_status(status, "bunch-generator", [](const auto& s) {
    return counter(s, "outcomes.arrived") == 1;
  })) << generator.stderr_text();
  outcomes.writer().write(outcome(1));
  auto old = outcome(2);
  old.header.wall_time_ns = 1;
  outcomes.writer().write(old);
  ASSERT_NO_FATAL_FAILURE(expect_status_and_clean_stop(generator, status, "bunch-generator", sent,
                                                       "landing_angle_deg",
                                                       {{"outcomes.arrived", 1},
                                                        {"outcomes.duplicate", 1},
                                                        {"outcomes.stale", 1},
                                                        {"bunches.pending", 1}}));
}
