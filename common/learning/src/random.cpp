#include "datethin/learning/random.hpp"

#include <cmath>
#include <numbers>

namespace datethin::learning {
namespace {

std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
  return (x << k) | (x >> (64 - k));
}

}  // namespace

Rng::Rng(std::uint64_t seed) noexcept {
  std::uint64_t s = seed;
  for (auto& word : state_) word = splitmix64(s);
}

std::uint64_t Rng::next_u64() noexcept {
  const std::uint64_t result = rotl(state_[1] * 5U, 7) * 9U;
  const std::uint64_t t = state_[1] << 17U;
  state_[2] ^= state_[0];
  state_[3] ^= state_[1];
  state_[1] ^= state_[2];
  state_[0] ^= state_[3];
  state_[2] ^= t;
  state_[3] = rotl(state_[3], 45);
  return result;
}

float Rng::uniform_float() noexcept {
  return static_cast<float>(next_u64() >> 40U) * 0x1.0p-24F;
}

double Rng::uniform_double() noexcept {
  return static_cast<double>(next_u64() >> 11U) * 0x1.0p-53;
}

float Rng::uniform_float(float lo, float hi) noexcept {
  return lo + (hi - lo) * uniform_float();
}

std::uint64_t Rng::uniform_index(std::uint64_t n) noexcept {
  // Reject the top partial block so every index is equally likely.
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
  std::uint64_t x = next_u64();
  while (x >= limit) x = next_u64();
  return x % n;
}

double Rng::normal() noexcept {
  double u1 = uniform_double();
  while (u1 <= 0.0) u1 = uniform_double();
  const double u2 = uniform_double();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::uint64_t derive_seed(std::uint64_t base_seed, std::uint64_t index) noexcept {
  std::uint64_t s = base_seed ^ (0xD1B54A32D192ED03ULL * (index + 1U));
  splitmix64(s);
  return splitmix64(s);
}

}  // namespace datethin::learning
