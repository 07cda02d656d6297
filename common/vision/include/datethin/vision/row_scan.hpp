// First and last non-zero byte of a mask row, eight bytes at a time: most of a bounding box's row
// is background, and the hull and the rachis walk only need each row's outermost pixels.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>

namespace datethin::vision {

/// Column of the first non-zero byte of row[lo, hi), or -1 when there is none.
[[nodiscard]] inline int first_nonzero(const std::uint8_t* row, int lo, int hi) {
  static_assert(std::endian::native == std::endian::little,
                "the lowest address is the word's lowest byte");
  int x = lo;
  for (; x + 8 <= hi; x += 8) {
    std::uint64_t word;
    std::memcpy(&word, row + x, sizeof word);
    if (word != 0) return x + std::countr_zero(word) / 8;
  }
  for (; x < hi; ++x) {
    if (row[x] != 0) return x;
  }
  return -1;
}

/// Column of the last non-zero byte of row[lo, hi), or -1 when there is none.
[[nodiscard]] inline int last_nonzero(const std::uint8_t* row, int lo, int hi) {
  int x = hi;
  for (; x - 8 >= lo; x -= 8) {
    std::uint64_t word;
    std::memcpy(&word, row + x - 8, sizeof word);
    if (word != 0) return x - 1 - std::countl_zero(word) / 8;
  }
  for (; x > lo; --x) {
    if (row[x - 1] != 0) return x - 1;
  }
  return -1;
}

/// Column of the first zero byte of row[lo, hi), or -1 when there is none: a mask row (bytes 0 or
/// 255), so inside a run of 255s a word with any zero byte is one that differs from all ones.
[[nodiscard]] inline int first_zero(const std::uint8_t* row, int lo, int hi) {
  int x = lo;
  for (; x + 8 <= hi; x += 8) {
    std::uint64_t word;
    std::memcpy(&word, row + x, sizeof word);
    if (word != ~std::uint64_t{0}) {
      for (int i = 0; i < 8; ++i) {
        if (row[x + i] == 0) return x + i;
      }
    }
  }
  for (; x < hi; ++x) {
    if (row[x] == 0) return x;
  }
  return -1;
}

}  // namespace datethin::vision
