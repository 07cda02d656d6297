#include "datethin/runtime/clock.hpp"

#include <gtest/gtest.h>

#include <limits>

using datethin::runtime::Clock;
using datethin::runtime::SimulatedTimeline;

TEST(SimulatedTimeline, AdvancesAtRateFactor) {
  SimulatedTimeline t;
  EXPECT_FALSE(t.active());
  t.update(1'000'000'000, 20.0, 5'000'000'000);
  EXPECT_TRUE(t.active());
  EXPECT_EQ(t.sim_at(5'000'000'000), 1'000'000'000);
  // 0.1 s of wall time at 20x is 2 s of simulated time.
  EXPECT_EQ(t.sim_at(5'100'000'000), 3'000'000'000);
}

TEST(SimulatedTimeline, NeverGoesBackwards) {
  SimulatedTimeline t;
  t.update(10'000'000'000, 1.0, 0);
  EXPECT_EQ(t.sim_at(2'000'000'000), 12'000'000'000);
  // A late sample with an older time must not move time back.
  t.update(11'000'000'000, 1.0, 2'000'000'000);
  EXPECT_GE(t.sim_at(2'000'000'000), 12'000'000'000);
}

TEST(SimulatedTimeline, FollowsARestartedClockOwnerBack) {
  SimulatedTimeline t;
  t.update(100'000'000'000, 20.0, 0);
  EXPECT_EQ(t.sim_at(10'000'000'000),
            300'000'000'000);  // 10 s of wall at 20x since the last sample
  // The owner restarted and began at 50 s: 250 s behind, more than 2 s of wall at 20x.
  t.update(50'000'000'000, 20.0, 10'000'000'000);
  EXPECT_EQ(t.sim_at(10'000'000'000), 50'000'000'000);
  EXPECT_EQ(t.sim_at(11'000'000'000), 70'000'000'000);
  // Jitter within the gap is still held.
  t.update(69'000'000'000, 20.0, 11'000'000'000);
  EXPECT_EQ(t.sim_at(11'000'000'000), 70'000'000'000);
}

TEST(SimulatedTimeline, PausedClockStandsStill) {
  SimulatedTimeline t;
  t.update(7, 0.0, 0);
  EXPECT_EQ(t.sim_at(1'000'000'000), 7);
}

TEST(Clock, WallUntilSimClockArrives) {
  Clock c;
  EXPECT_FALSE(c.simulated());
  const auto wall = datethin::runtime::wall_now_ns();
  EXPECT_NEAR(static_cast<double>(c.now_ns()), static_cast<double>(wall), 1e9);
  c.on_sim_clock(42'000'000'000, 10.0);
  EXPECT_TRUE(c.simulated());
  EXPECT_GE(c.now_ns(), 42'000'000'000);
  EXPECT_LT(c.now_ns(), 43'000'000'000 + 10LL * 1'000'000'000);
  EXPECT_EQ(c.wall_duration(std::chrono::seconds(10)), std::chrono::seconds(1));
}

TEST(SimulatedTimeline, OutlandishSamplesSaturateInsteadOfOverflowing) {
  // SimClock comes off the network: a huge rate factor or times near the int64 limits must give a
  // clamped time, not an overflowing conversion.
  SimulatedTimeline t;
  t.update(9'000'000'000'000'000'000, 1e300, 0);
  EXPECT_EQ(t.sim_at(1'000'000'000), std::numeric_limits<std::int64_t>::max());
  SimulatedTimeline u;
  u.update(0, 1.0, std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(u.sim_at(std::numeric_limits<std::int64_t>::min()),
            0);  // elapsed overflows: counts as none
  Clock c;
  c.on_sim_clock(0, 1e-300);
  EXPECT_EQ(c.wall_duration(std::chrono::seconds(1)), std::chrono::hours(24));
  SimulatedTimeline v;
  v.update(-5, 2.0, 10);
  EXPECT_EQ(v.sim_at(20), 15);
}
