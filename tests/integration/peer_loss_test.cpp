// A service that loses the peers of an input says so (common/dds ServiceNode, docs/services.md,
// Faults and restarts): tdmp-planner follows ArmState (deadline QoS); a probe writes ArmState until
// the planner has one, then falls silent (deadline missed), is destroyed (the input's last live
// writer is gone) and comes back (a writer again). Each shows in the planner's ServiceStatus.
#include "datethin/dds/fields.hpp"
#include "datethin/dds/sample.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <optional>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {

// Waits until tdmp-planner publishes a status that satisfies `ok`.
bool wait_for_status(Probe<datethin_ServiceStatus>& status,
                     const std::function<bool(const datethin_ServiceStatus&)>& ok) {
  bool found = false;
  (void)status.collect(
      [&](const auto& all) {
        for (const auto& s : all) {
          if (dds::get_string(s->service) == "tdmp-planner" && ok(*s)) found = true;
        }
        return found;
      },
      30s);
  return found;
}

}  // namespace

TEST(PeerLoss, ServiceStatusSaysWhenTheLastWriterOfAnInputIsLostAndWhenOneIsBack) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_ServiceStatus> status(participant);
  std::optional<dds::Writer<datethin_ArmState>> arm(std::in_place, participant);
  Process planner(bin_path("tdmp-planner"), {}, domain.id());
  ASSERT_TRUE(arm->wait_for_matched(1, 30s)) << planner.stderr_text();

  dds::Owned<datethin_ArmState> state;
  dds::set_string(state->arm_id, "arm-1");
  state->tool_pose.orientation.w = 1.0;
  state->tool_pose.position_m = {0.5, 0.0, 0.5};
  // ArmState is best-effort: write until the planner has one (a status arrives about once a
  // second).
  EXPECT_TRUE(wait_for_status(status, [&](const auto& s) {
    arm->write(*state);
    return s.received >= 1;
  })) << planner.stderr_text();
  // Then silence: the reader's deadline (twice the writer's 500 ms) passes.
  EXPECT_TRUE(wait_for_status(status, [](const auto& s) {
    return counter(s, "deadline_missed.ArmState") >= 1;
  })) << planner.stderr_text();

  arm.reset();  // the last (only) live writer of ArmState goes away
  std::string last_error;
  EXPECT_TRUE(wait_for_status(status, [&](const auto& s) {
    if (counter(s, "peers_lost.ArmState") != 1) return false;
    last_error = dds::get_string(s.last_error);
    return true;
  })) << planner.stderr_text();
  EXPECT_EQ(last_error, "no live writer of ArmState (writer lost)");
  EXPECT_THAT(planner.stderr_text(), testing::HasSubstr("\"writer lost\" topic=ArmState"));

  arm.emplace(participant);  // a writer again
  EXPECT_TRUE(wait_for_status(status, [](const auto& s) {
    return counter(s, "peers_back.ArmState") == 1;
  })) << planner.stderr_text();
  EXPECT_THAT(planner.stderr_text(), testing::HasSubstr("\"writer back\" topic=ArmState"));

  const auto stopped = planner.stop();
  EXPECT_TRUE(stopped.exited && stopped.code == 0) << planner.stderr_text();
}
