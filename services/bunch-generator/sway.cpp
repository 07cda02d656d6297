#include "sway.hpp"

#include "datethin/bunch/ground_truth.hpp"

#include <cmath>
#include <numbers>

#include "datethin/runtime/units.hpp"

namespace datethin::generator {

double SwayMotion::angle_deg_at(std::int64_t time_ns) const {
  if (amplitude_deg == 0.0) return 0.0;
  // Reduce the elapsed time modulo the period in integer nanoseconds first: hours into a run the
  // phase keeps full precision instead of losing it in a large double.
  const auto period_ns = static_cast<std::int64_t>(std::llround(period_s * 1e9));
  std::int64_t into_period_ns = (time_ns - start_time_ns) % period_ns;
  if (into_period_ns < 0) into_period_ns += period_ns;
  const double cycle = static_cast<double>(into_period_ns) / static_cast<double>(period_ns);
  return amplitude_deg * std::sin(phase_rad + 2.0 * std::numbers::pi * cycle);
}

Eigen::Isometry3d SwayMotion::pose_at(const Eigen::Isometry3d& rest_base_T_bunch,
                                      std::int64_t time_ns) const {
  const double angle_rad = angle_deg_at(time_ns) * runtime::kRadPerDeg;
  Eigen::Isometry3d swing = Eigen::Isometry3d::Identity();
  swing.linear() = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
  // Rotate about the pivot: p -> pivot + R (p - pivot).
  swing.translation() = pivot_m - swing.linear() * pivot_m;
  return swing * rest_base_T_bunch;
}

SwayMotion make_sway(const bunch::Bunch& bunch, const Eigen::Isometry3d& rest_base_T_bunch,
                     const SwaySettings& settings, std::int64_t start_time_ns,
                     bunch::Engine& phase_engine) {
  SwayMotion sway;
  // The bunch hangs from the tree at the top of its viewed rachis; the stalk continues upward.
  const Eigen::Vector3d rachis_top_cm = bunch.rachis.viewed_length_cm * bunch.rachis.axis();
  sway.pivot_m = bunch::to_base_m(rest_base_T_bunch, rachis_top_cm) +
                 settings.stalk_length_m * Eigen::Vector3d::UnitZ();
  const double azimuth_rad = settings.axis_azimuth_deg * runtime::kRadPerDeg;
  sway.axis = Eigen::Vector3d(std::cos(azimuth_rad), std::sin(azimuth_rad), 0.0);
  sway.amplitude_deg = settings.amplitude_deg;
  sway.period_s = settings.period_s;
  sway.phase_rad = bunch::uniform(phase_engine, 0.0, 2.0 * std::numbers::pi);
  sway.start_time_ns = start_time_ns;
  return sway;
}

}  // namespace datethin::generator
