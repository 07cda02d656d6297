// Bad SafetyStop samples: refused with a reason that names the problem, counted, and the next good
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

TEST(BadInput, SafetyStop) {
  LoneArm a;
  dds::Writer<datethin_SafetyStop> safety(a.participant);
  dds::Reader<datethin_ArmState> states(a.participant);
  ASSERT_TRUE(a.matched(safety)) << a.arm.stderr_text();
  const auto stop = [&](const char* source, std::uint32_t command, std::int64_t wall_ns) {
    datethin_SafetyStop s{};
    s.header.wall_time_ns = wall_ns;
    dds::set_string(s.source, source);
    set_raw(s.command, command);
    dds::set_string(s.reason, "bad input test");
    safety.write(s);
  };
  // The mode of the first ArmState published after now (older ones are dropped).
  const auto next_mode = [&]() -> std::optional<std::uint32_t> {
    (void)states.take();
    std::optional<std::uint32_t> mode;
    (void)wait_until(
        [&] {
          for (const auto& s : states.take()) {
            if (s.valid() && !mode) mode = dds::enum_raw(s.data->mode);
          }
          return mode.has_value();
        },
        10s);
    return mode;
  };
  const auto mode_becomes = [&](datethin_ArmMode mode) {
    return wait_until([&] { return next_mode() == static_cast<std::uint32_t>(mode); }, 10s);
  };

  // An unknown command: the DDS writer refuses it (Cyclone checks enums when it serializes).
#if !defined(__SANITIZE_ADDRESS__)  // Cyclone leaks its serialisation buffer on a refused write
  EXPECT_THROW(stop("operator", 7, runtime::wall_now_ns()), dds::Error);
#endif
  std::size_t refusals = 0;
  stop("", datethin_SAFETY_HOLD, runtime::wall_now_ns());
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(a.arm, "SafetyStop", refusals, "source is empty"));
  EXPECT_EQ(next_mode(), static_cast<std::uint32_t>(datethin_ARM_IDLE));  // neither held the arm

  stop("operator", datethin_SAFETY_HOLD, runtime::wall_now_ns());
  ASSERT_TRUE(mode_becomes(datethin_ARM_HOLDING)) << a.arm.stderr_text();
  // Its own RESUME releases it (an older, late one does not: tests/unit/arm_sim_node).
  stop("operator", datethin_SAFETY_RESUME, runtime::wall_now_ns());
  ASSERT_TRUE(mode_becomes(datethin_ARM_IDLE)) << a.arm.stderr_text();
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(a.arm, a.status, "arm-sim", 1, "source is empty"));
}
