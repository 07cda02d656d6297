#pragma once
// The runtime's clock. Services ask it for "now" and for how long to wait; it follows SimClock
// when a simulation publishes one (like ROS's /clock) and the wall clock otherwise, so a run at
// 20x behaves like a run at 1x, only sooner.

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>

namespace datethin::runtime {

std::int64_t wall_now_ns();       // CLOCK_REALTIME, for time stamps across processes
std::int64_t monotonic_now_ns();  // CLOCK_MONOTONIC, for waits and rates

// Pure mapping from wall time to simulated time, fed by SimClock samples.
// Between samples, simulated time advances at the last rate factor.
class SimulatedTimeline {
 public:
  void update(std::int64_t sim_time_ns, double rate_factor, std::int64_t monotonic_ns);
  [[nodiscard]] bool active() const { return last_.has_value(); }
  // Simulated time at `monotonic_ns`; never goes backwards across updates, except when a sample
  // lies more than kOwnerRestartWall (times the rate) behind: a restarted clock owner.
  [[nodiscard]] std::int64_t sim_at(std::int64_t monotonic_ns) const;
  static constexpr std::chrono::nanoseconds kOwnerRestartWall{std::chrono::seconds(2)};
  [[nodiscard]] double rate_factor() const { return last_ ? last_->rate_factor : 1.0; }

 private:
  struct Anchor {
    std::int64_t sim_ns;
    std::int64_t monotonic_ns;
    double rate_factor;
  };
  std::optional<Anchor> last_;
  mutable std::int64_t high_water_ns_ = 0;  // monotone output despite jitter
};

// Thread-safe clock used by services.
class Clock {
 public:
  // Simulated time when following SimClock, else wall time (CLOCK_REALTIME), in ns.
  [[nodiscard]] std::int64_t now_ns() const;
  [[nodiscard]] double now_s() const { return static_cast<double>(now_ns()) * 1e-9; }
  [[nodiscard]] bool simulated() const;
  [[nodiscard]] double rate_factor() const;
  // How long to wait on the wall clock for `sim_duration` to pass on this clock.
  [[nodiscard]] std::chrono::nanoseconds wall_duration(std::chrono::nanoseconds sim_duration) const;

  void on_sim_clock(std::int64_t sim_time_ns, double rate_factor);

 private:
  mutable std::mutex mutex_;
  SimulatedTimeline timeline_;
};

}  // namespace datethin::runtime
