#include "datethin/runtime/clock.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

namespace datethin::runtime {
namespace {
std::int64_t read_clock(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}
}  // namespace

std::int64_t wall_now_ns() {
  return read_clock(CLOCK_REALTIME);
}
std::int64_t monotonic_now_ns() {
  return read_clock(CLOCK_MONOTONIC);
}

void SimulatedTimeline::update(std::int64_t sim_time_ns, double rate_factor,
                               std::int64_t monotonic_ns) {
  if (!std::isfinite(rate_factor) || rate_factor < 0.0) rate_factor = 0.0;
  // A sample further behind than the rate covers in kOwnerRestartWall is a new clock owner (the
  // old one restarted and began its time anew), not jitter: follow it back. Holding the high
  // water would stop this clock for good, as the new owner runs at the same rate behind it.
  if (last_) {
    const double restart_gap_ns =
        std::max(1.0, rate_factor) * static_cast<double>(kOwnerRestartWall.count());
    if (static_cast<double>(high_water_ns_) - static_cast<double>(sim_time_ns) > restart_gap_ns) {
      high_water_ns_ = sim_time_ns;
    }
  }
  last_ = Anchor{sim_time_ns, monotonic_ns, rate_factor};
}

std::int64_t SimulatedTimeline::sim_at(std::int64_t monotonic_ns) const {
  if (!last_) return 0;
  // In double and clamped: SimClock samples come off the network, and a huge rate factor or
  // time stamps near the int64 limits must saturate rather than overflow.
  const double elapsed =
      (static_cast<double>(monotonic_ns) - static_cast<double>(last_->monotonic_ns)) *
      last_->rate_factor;
  std::int64_t t = last_->sim_ns;
  if (elapsed > 0.0) {
    const bool fits = elapsed < 9.0e18;  // below 2^63, so the conversion is defined
    if (!fits || __builtin_add_overflow(last_->sim_ns, static_cast<std::int64_t>(elapsed), &t)) {
      t = std::numeric_limits<std::int64_t>::max();
    }
  }
  // Samples arrive with jitter; keep time monotone for the reader.
  high_water_ns_ = std::max(high_water_ns_, t);
  return high_water_ns_;
}

std::int64_t Clock::now_ns() const {
  std::lock_guard lock(mutex_);
  if (!timeline_.active()) return wall_now_ns();
  return timeline_.sim_at(monotonic_now_ns());
}

bool Clock::simulated() const {
  std::lock_guard lock(mutex_);
  return timeline_.active();
}

double Clock::rate_factor() const {
  std::lock_guard lock(mutex_);
  return timeline_.rate_factor();
}

std::chrono::nanoseconds Clock::wall_duration(std::chrono::nanoseconds sim_duration) const {
  const double rate = rate_factor();
  if (rate <= 0.0) return std::chrono::milliseconds(10);  // paused: poll
  // Clamped to a day: a rate factor of 1e-300 off the network must not overflow the conversion.
  const double wall_ns =
      std::clamp(static_cast<double>(sim_duration.count()) / rate, -86'400e9, 86'400e9);
  return std::chrono::nanoseconds(static_cast<std::int64_t>(wall_ns));
}

void Clock::on_sim_clock(std::int64_t sim_time_ns, double rate_factor) {
  std::lock_guard lock(mutex_);
  timeline_.update(sim_time_ns, rate_factor, monotonic_now_ns());
}

}  // namespace datethin::runtime
