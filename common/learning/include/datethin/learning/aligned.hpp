#pragma once
// Cache-line aligned float storage for the network.
//
// Why: with AVX/FMA, Eigen's matrix-vector kernels peel a different number of leading elements
// depending on where a buffer starts, so the rounding of a product depended on what malloc happened
// to return and the same seed gave weights differing in the last bit. With every buffer starting on
// a 64-byte boundary (and fixed offsets inside it) the arithmetic is the same on every run.
#include <cstddef>
#include <new>
#include <vector>

namespace datethin::learning {

template <typename T>
struct CacheAlignedAllocator {
  using value_type = T;
  static constexpr std::align_val_t alignment{64};
  CacheAlignedAllocator() noexcept = default;
  template <typename U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U>&) noexcept {
  }  // NOLINT(google-explicit-constructor)
  [[nodiscard]] T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), alignment));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, alignment); }
  template <typename U>
  friend bool operator==(const CacheAlignedAllocator&, const CacheAlignedAllocator<U>&) noexcept {
    return true;
  }
};

/// Flat float parameters/buffers starting on a 64-byte boundary.
using AlignedFloats = std::vector<float, CacheAlignedAllocator<float>>;

}  // namespace datethin::learning
