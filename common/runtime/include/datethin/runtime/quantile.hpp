#pragma once
// The one quantile definition of the project's figures (the main job's report and every bench):
// linear interpolation between the closest ranks, R's and NumPy's default ("type 7"), so the p50
// of {1, 2, 3, 4} is 2.5 and the p99 of 1..100 is 99.01.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace datethin::runtime {

// Throws std::invalid_argument for no values or a fraction outside [0, 1].
[[nodiscard]] inline double quantile(std::vector<double> values, double fraction) {
  if (values.empty()) throw std::invalid_argument("quantile of an empty set");
  if (!(fraction >= 0.0 && fraction <= 1.0))
    throw std::invalid_argument("quantile fraction outside [0, 1]");
  std::sort(values.begin(), values.end());
  const double rank = fraction * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double weight = rank - static_cast<double>(below);
  return values[below] + weight * (values[above] - values[below]);
}

}  // namespace datethin::runtime
