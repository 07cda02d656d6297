#pragma once
// The sway of a bunch: a kinematic pendulum about a pivot above the bunch, and the elapsed-time
// counter the generator schedules with. Pure C++, no DDS; the formulas are the contract that
// BunchTruth.sway carries (docs/bunch-generator.md), so arm-sim can compute the same pose.

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/random.hpp"

#include <Eigen/Geometry>

#include <cstdint>

namespace datethin::generator {

struct SwayMotion {
  Eigen::Vector3d pivot_m{Eigen::Vector3d::Zero()};  // base frame
  Eigen::Vector3d axis{Eigen::Vector3d::UnitX()};    // unit, horizontal
  double amplitude_deg = 0.0;
  double period_s = 1.0;
  double phase_rad = 0.0;
  std::int64_t start_time_ns = 0;  // runtime-clock time at which phase_rad applies

  // theta(t) = amplitude * sin(phase + 2 pi (t - start) / period); 0 is the rest pose.
  [[nodiscard]] double angle_deg_at(std::int64_t time_ns) const;
  // base_T_bunch at `time_ns`: the rest pose turned by theta(t) about the axis through the pivot.
  [[nodiscard]] Eigen::Isometry3d pose_at(const Eigen::Isometry3d& rest_base_T_bunch,
                                          std::int64_t time_ns) const;
};

struct SwaySettings {
  double amplitude_deg = 4.0;
  double period_s = 6.0;
  double axis_azimuth_deg = 0.0;
  double stalk_length_m = 0.4;
};

// The sway of `bunch` placed at `rest_base_T_bunch`: pivot at the top of the viewed rachis plus the
// stalk straight up, axis horizontal at the azimuth, phase drawn U(0, 2 pi) from `phase_engine`
// (one engine call). Amplitude 0 gives a still bunch with the same fields filled.
[[nodiscard]] SwayMotion make_sway(const bunch::Bunch& bunch,
                                   const Eigen::Isometry3d& rest_base_T_bunch,
                                   const SwaySettings& settings, std::int64_t start_time_ns,
                                   bunch::Engine& phase_engine);

// Seconds elapsed on the runtime clock, fed with (now, simulated?) on every tick. The clock jumps
// when it switches from wall time to SimClock (or back); that tick adds nothing, so rates and
// timeouts keep counting from where they were instead of leaping by the difference of the clocks.
class ElapsedClock {
 public:
  double update(std::int64_t now_ns, bool simulated) {
    if (started_ && simulated == simulated_ && now_ns > last_ns_) {
      elapsed_s_ += static_cast<double>(now_ns - last_ns_) * 1e-9;
    }
    // Time that goes backwards (a restarted SimClock owner) is not subtracted; counting goes on
    // from the new time, so the batch does not wait for the new clock to pass the old one.
    last_ns_ = now_ns;
    started_ = true;
    simulated_ = simulated;
    return elapsed_s_;
  }
  [[nodiscard]] double elapsed_s() const { return elapsed_s_; }

 private:
  bool started_ = false;
  bool simulated_ = false;
  std::int64_t last_ns_ = 0;
  double elapsed_s_ = 0.0;
};

}  // namespace datethin::generator
