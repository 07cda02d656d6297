// The runtime Clock is shared by a service's DDS listener thread (SimClock samples) and its worker
// threads (now, waits): its own binary, labelled `tsan` as well as `unit`, so scripts/test-tsan.sh
// runs it under ThreadSanitizer.
#include "datethin/runtime/clock.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

using datethin::runtime::Clock;

TEST(ClockThreads, ReadersSeeMonotoneTimeWhileSimClockSamplesArrive) {
  Clock clock;
  clock.on_sim_clock(1'000'000'000, 5.0);
  std::atomic<bool> stop{false};
  std::atomic<int> backwards{0};
  std::atomic<long> reads{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < 3; ++r) {
    readers.emplace_back([&] {
      std::int64_t last = 0;
      while (!stop.load()) {
        const std::int64_t now = clock.now_ns();
        if (now < last) ++backwards;
        last = now;
        (void)clock.wall_duration(std::chrono::milliseconds(100));
        (void)clock.simulated();
        ++reads;
      }
    });
  }
  // The listener: samples with jitter (an older time now and then), rate changes, a pause.
  for (int i = 0; i < 2000; ++i) {
    const std::int64_t sim =
        1'000'000'000 + static_cast<std::int64_t>(i) * 1'000'000 - (i % 7 == 0 ? 3'000'000 : 0);
    clock.on_sim_clock(sim, i % 500 == 0 ? 0.0 : 1.0 + (i % 5));
  }
  while (reads.load() < 3000) std::this_thread::yield();
  stop = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(backwards.load(), 0);
  EXPECT_TRUE(clock.simulated());
}
