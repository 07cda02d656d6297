// Bad BunchTruth samples: refused with a reason that names the problem, counted, and the next good
// sample gives the normal output (kit/bad_input.hpp).
#include "bad_input.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "lone_arm.hpp"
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

TEST(BadInput, BunchTruth) {
  LoneArm a;
  dds::Writer<datethin_BunchTruth> truths(a.participant);
  ASSERT_TRUE(a.matched(truths)) << a.arm.stderr_text();
  ASSERT_TRUE(a.matched(a.trajectories));
  ASSERT_TRUE(a.outcomes.reader().wait_for_matched(1, 20s));

  // Oversized: more fruitlets than any bunch has (the IDL bounds allow 720 x 256).
  auto many = std::make_shared<std::vector<datethin_Fruitlet>>(
      256, datethin_Fruitlet{{0.85, 0.12, 1.4}, 0.01});
  auto crowded = std::make_shared<std::vector<datethin_Spikelet>>(200);
  for (auto& sp : *crowded) dds::borrow(sp.fruitlets, many->data(), many->size());
  using Case = BadCase<datethin_BunchTruth>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown whorl", "whorl 9 is not a Whorl", [](auto& t) { set_raw(t.whorl, 9); }},
      {"unknown epoch", "epoch 9 is not an Epoch", [](auto& t) { set_raw(t.epoch, 9); }},
  };
  std::vector<Case> cases{
      {"bunch id 0", "bunch_id 0 is reserved", [](auto& t) { t.bunch_id = 0; }},
      {"negative remaining length", "remaining_length_cm = -1 is outside",
       [](auto& t) { t.remaining_length_cm = -1; }},
      {"bundling point 100 m away", "bundling_point_m distance from the base",
       [](auto& t) {
         t.bundling_point_m = {100, 0, 1};
       }},
      {"bunch orientation not a unit quaternion", "bunch_pose.orientation is not a unit quaternion",
       [](auto& t) {
         t.bunch_pose.orientation = {2.0, 0.0, 0.0, 0.0};
       }},
      {"unknown cluster", "spikelets[0].cluster 7 is not 0, 1 or 2",
       [](auto& t) { t.spikelets._buffer[0].cluster = 7; }},
      {"negative fruitlet radius", "spikelets[0].fruitlets[1].radius_m = -0.01 is outside",
       [](auto& t) { t.spikelets._buffer[0].fruitlets._buffer[1].radius_m = -0.01; }},
      {"sway of 200 deg", "sway.amplitude_deg = 200 is outside [0, 90]",
       [](auto& t) { t.sway.amplitude_deg = 200; }},
      {"sway without a period", "sway.period_s = 0 must be positive",
       [](auto& t) {
         t.sway.amplitude_deg = 4;
         t.sway.period_s = 0;
       }},
      {"oversized: 51200 fruitlets", "51200 fruitlets, at most 50000",
       [crowded](auto& t) { dds::borrow(t.spikelets, crowded->data(), crowded->size()); }},
  };
  {
    TruthSample base(1);
    auto numeric = non_finite_cases(base.t);
    cases.insert(cases.end(), numeric.begin(), numeric.end());
  }
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_BunchTruth>(
      a.arm, "BunchTruth", cases,
      [&](const Case& c) {
        TruthSample s(++next_id);
        c.spoil(s.t);
        truths.write(s.t);
      },
      unsendable);

  // The good truth of bunch 7 (a stale or repeated truth: tests/unit/arm_sim_node).
  TruthSample good(7);
  truths.write(good.t);
  ASSERT_TRUE(wait_status(a.status, "arm-sim", [](const auto& s) {
    return counter(s, "truth.accepted") >= 1;
  })) << a.arm.stderr_text();

  // Bunch 7's cut is scored against the good truth.
  TrajectorySample cut(7, kGoalA);
  cut.t.bunch_id = 7;
  a.trajectories.write(cut.t);
  const auto o = a.outcome_of(7);
  ASSERT_TRUE(o.has_value()) << a.arm.stderr_text();
  EXPECT_EQ((*o)->status, datethin_STATUS_DONE) << dds::get_string((*o)->reason);
  EXPECT_DOUBLE_EQ((*o)->true_remaining_length_cm, 14.0);
  EXPECT_EQ((*o)->fruits_left, 1);
  EXPECT_EQ((*o)->fruits_target, 1);
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(a.arm, a.status, "arm-sim", sent, "non-finite value in"));
}
