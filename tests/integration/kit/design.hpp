#pragma once
// Fixed pseudo-random test designs (e.g. training tuples): a small LCG, so tests need no library
// RNG and every run draws the same numbers for the same seed.

#include <cstdint>

namespace datethin::testkit {

class DesignDraws {
 public:
  explicit DesignDraws(std::uint64_t seed) : s_(seed) {}
  // Uniform in [lo, hi) from the top 53 bits of the next state.
  double uniform(double lo, double hi) {
    s_ = s_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(s_ >> 11) / 9007199254740992.0;
  }

 private:
  std::uint64_t s_;
};

}  // namespace datethin::testkit
