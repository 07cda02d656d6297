#pragma once
// The f-quantile of a bench's timings (nearest rank; 0 for none), shared by bench/stack's programs.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace datethin::bench {

inline double quantile(std::vector<double> v, double f) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[static_cast<std::size_t>(f * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace datethin::bench
