#pragma once
// Seeded pseudo-random generator for everything the learning library draws.
// The standard library's distributions are implementation-defined, so the draws are our own:
// the same seed gives the same numbers with any standard library.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace datethin::learning {

/// xoshiro256** seeded through splitmix64. Small, fast, and passes BigCrush.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) noexcept;

  std::uint64_t next_u64() noexcept;
  /// Uniform in [0, 1) with 24 random bits (exactly representable in float).
  float uniform_float() noexcept;
  /// Uniform in [0, 1) with 53 random bits.
  double uniform_double() noexcept;
  /// Uniform in [lo, hi).
  float uniform_float(float lo, float hi) noexcept;
  /// Uniform integer in [0, n), unbiased (rejection); n must be > 0.
  std::uint64_t uniform_index(std::uint64_t n) noexcept;
  /// Standard normal draw (Box-Muller, no cached second value so the stream stays simple).
  double normal() noexcept;

  /// Fisher-Yates shuffle driven by this generator.
  template <typename T>
  void shuffle(std::vector<T>& values) noexcept {
    for (std::size_t i = values.size(); i > 1; --i) {
      const auto j = static_cast<std::size_t>(uniform_index(i));
      std::swap(values[i - 1], values[j]);
    }
  }

 private:
  std::uint64_t state_[4];
};

/// Derives an independent seed for sub-task `index` (e.g. one grid configuration) from a base seed,
/// so results do not depend on which thread runs which task.
std::uint64_t derive_seed(std::uint64_t base_seed, std::uint64_t index) noexcept;

}  // namespace datethin::learning
