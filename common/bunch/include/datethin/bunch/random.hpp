#pragma once
// The project's own distributions over a caller-supplied engine. std::*_distribution is
// implementation-defined (libstdc++ and libc++ give different values for the same engine state), so
// every draw in the bunch model goes through these functions. std::mt19937_64's output sequence is
// fixed by the standard, which makes (seed -> bunch) reproducible across standard libraries.
#include <cmath>
#include <cstdint>
#include <random>

namespace datethin::bunch {

using Engine = std::mt19937_64;

// The per-fruitlet draws are inline where no multiply-add can be fused into them (a bunch takes
// about 9,000 of each, and a call costs as much as the draw). `uniform` stays in distribution.cpp,
// which is compiled with -ffp-contract=off: inlined into a caller built with FMA it could round
// differently.

/// Uniform on [0, 1) with 53 random bits (one engine call).
[[nodiscard]] inline double uniform01(Engine& engine) {
  // Top 53 bits -> exactly representable doubles in [0, 1).
  return static_cast<double>(engine() >> 11U) * 0x1.0p-53;
}
/// Uniform on [low, high).
[[nodiscard]] double uniform(Engine& engine, double low, double high);
/// Triangular with minimum, mode and maximum (thesis notation Triang(a, b, c)); inverse CDF.
[[nodiscard]] double triangular(Engine& engine, double minimum, double mode, double maximum);
/// True with probability p (one engine call).
[[nodiscard]] inline bool bernoulli(Engine& engine, double p) {
  return uniform01(engine) < p;
}
/// Exponential with the given rate (mean 1 / rate); inverse CDF.
[[nodiscard]] inline double exponential(Engine& engine, double rate) {
  // 1 - u lies in (0, 1], so the logarithm is finite.
  return -std::log(1.0 - uniform01(engine)) / rate;
}
/// Standard normal scaled by sigma (Box-Muller, two engine calls, the second variate discarded so
/// the number of engine calls per draw is fixed).
[[nodiscard]] double normal(Engine& engine, double sigma);
/// Normal noise clipped to +-2 sigma: small noise must never turn a length negative.
[[nodiscard]] double clipped_normal(Engine& engine, double sigma);

/// SplitMix64 finaliser: derives independent per-bunch and per-purpose seeds from one seed.
[[nodiscard]] constexpr std::uint64_t mix_seed(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31U);
}

}  // namespace datethin::bunch
