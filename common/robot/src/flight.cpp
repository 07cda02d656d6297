#include "datethin/robot/flight.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace datethin::robot {

namespace {

struct State {
  Eigen::Vector3d p;
  Eigen::Vector3d v;
};

Eigen::Vector3d acceleration(const Eigen::Vector3d& v, double drag_per_m, double g) {
  return Eigen::Vector3d(0.0, 0.0, -g) - drag_per_m * v.norm() * v;
}

State rk4(const State& s, double h, double c, double g) {
  const Eigen::Vector3d k1p = s.v;
  const Eigen::Vector3d k1v = acceleration(s.v, c, g);
  const Eigen::Vector3d v2 = s.v + 0.5 * h * k1v;
  const Eigen::Vector3d k2v = acceleration(v2, c, g);
  const Eigen::Vector3d v3 = s.v + 0.5 * h * k2v;
  const Eigen::Vector3d k3v = acceleration(v3, c, g);
  const Eigen::Vector3d v4 = s.v + h * k3v;
  const Eigen::Vector3d k4v = acceleration(v4, c, g);
  return {s.p + h / 6.0 * (k1p + 2.0 * v2 + 2.0 * v3 + v4),
          s.v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)};
}

// Cubic Hermite interpolant of one coordinate over a step of length h, at s in [0, 1].
double hermite(double y0, double dy0, double y1, double dy1, double h, double s) {
  const double s2 = s * s;
  const double s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * dy0 + (-2 * s3 + 3 * s2) * y1 +
         (s3 - s2) * h * dy1;
}

bool finite(const ReleaseState& r) {
  return r.position_m.allFinite() && r.velocity_mps.allFinite();
}

}  // namespace

const char* to_string(FlightModel model) noexcept {
  switch (model) {
    case FlightModel::ballistic:
      return "ballistic";
    case FlightModel::adapted:
      return "adapted";
  }
  return "unknown";
}

std::optional<FlightModel> flight_model_from_string(std::string_view name) noexcept {
  if (name == "ballistic") return FlightModel::ballistic;
  if (name == "adapted") return FlightModel::adapted;
  return std::nullopt;
}

Landing landing_at(const Eigen::Vector3d& floor_point_m, double flight_time_s,
                   const Eigen::Vector3d& launch_velocity_mps) {
  Landing l;
  l.position_m = Eigen::Vector3d(floor_point_m.x(), floor_point_m.y(), 0.0);
  l.radius_m = std::hypot(floor_point_m.x(), floor_point_m.y());
  l.angle_deg = std::atan2(floor_point_m.y(), floor_point_m.x()) * 180.0 / std::numbers::pi;
  l.flight_time_s = flight_time_s;
  l.launch_velocity_mps = launch_velocity_mps;
  return l;
}

std::optional<Landing> ballistic_landing(const ReleaseState& r, double g) {
  if (!finite(r) || !(g > 0.0) || r.position_m.z() < 0.0) return std::nullopt;
  const Eigen::Vector3d& p = r.position_m;
  const Eigen::Vector3d& v = r.velocity_mps;
  // z(t) = p.z + v.z t - g t^2 / 2 = 0, the later root (p.z >= 0, so the discriminant is >= 0).
  const double t = (v.z() + std::sqrt(v.z() * v.z() + 2.0 * g * p.z())) / g;
  return landing_at({p.x() + v.x() * t, p.y() + v.y() * t, 0.0}, t, v);
}

std::optional<Landing> drag_landing(const ReleaseState& r, double c, double g, double h,
                                    double max_time_s) {
  if (!finite(r) || !(g > 0.0) || !(c >= 0.0) || !(h > 0.0) || r.position_m.z() < 0.0)
    return std::nullopt;
  State s{r.position_m, r.velocity_mps};
  if (s.p.z() == 0.0 && s.v.z() <= 0.0) return landing_at(s.p, 0.0, r.velocity_mps);
  const auto steps = static_cast<long>(std::ceil(max_time_s / h));
  for (long k = 0; k < steps; ++k) {
    const State next = rk4(s, h, c, g);
    if (!next.p.allFinite()) return std::nullopt;
    if (next.p.z() <= 0.0) {
      // The floor crossing lies in this step: bisect z on the step's cubic Hermite interpolant
      // (exact for drag-free flight, O(h^4) otherwise).
      double lo = 0.0;
      double hi = 1.0;
      for (int i = 0; i < 80 && hi - lo > 1e-16; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (hermite(s.p.z(), s.v.z(), next.p.z(), next.v.z(), h, mid) > 0.0)
          lo = mid;
        else
          hi = mid;
      }
      const double u = 0.5 * (lo + hi);
      const Eigen::Vector3d floor(hermite(s.p.x(), s.v.x(), next.p.x(), next.v.x(), h, u),
                                  hermite(s.p.y(), s.v.y(), next.p.y(), next.v.y(), h, u), 0.0);
      return landing_at(floor, (static_cast<double>(k) + u) * h, r.velocity_mps);
    }
    s = next;
  }
  return std::nullopt;
}

double release_speed_factor(const AdaptedFlightParameters& a, double beta_deg, double radius_m) {
  const double angle = beta_deg / a.angle_reference_deg;
  const double shortfall = std::max(0.0, (a.radius_reference_m - radius_m) / a.radius_span_m);
  const double k = 1.0 - a.angle_penalty * angle * angle - a.radius_penalty * shortfall;
  return std::clamp(k, a.min_factor, 1.0);
}

std::optional<Landing> adapted_landing(const ReleaseState& r, double beta_deg, double radius_m,
                                       const AdaptedFlightParameters& a, double g) {
  if (!std::isfinite(beta_deg) || !std::isfinite(radius_m)) return std::nullopt;
  ReleaseState launched = r;
  launched.velocity_mps = release_speed_factor(a, beta_deg, radius_m) * r.velocity_mps;
  return drag_landing(launched, a.drag_per_m, g, a.step_s, a.max_time_s);
}

std::optional<Landing> land(FlightModel model, const ReleaseState& r, double beta_deg,
                            double radius_m, const FlightParameters& f) {
  if (model == FlightModel::adapted)
    return adapted_landing(r, beta_deg, radius_m, f.adapted, f.gravity_mps2);
  return ballistic_landing(r, f.gravity_mps2);
}

}  // namespace datethin::robot
