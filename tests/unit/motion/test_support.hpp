#pragma once
// Shared helpers for the motion tests: a synthetic minimum-jerk demo with a lateral bump.
#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace datethin::motion::test {

inline std::vector<Eigen::Vector3d> bump_demo(std::size_t n, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, double bump_m = 0.1) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double u = static_cast<double>(k) / static_cast<double>(n - 1);
    const double s = 10 * u * u * u - 15 * u * u * u * u + 6 * u * u * u * u * u;
    const double bump = bump_m * std::sin(M_PI * s) * std::sin(M_PI * s);
    out.push_back(a + s * (b - a) + Eigen::Vector3d(0.0, bump, 0.5 * bump));
  }
  return out;
}

}  // namespace datethin::motion::test
