// first_nonzero / last_nonzero / first_zero against a byte-by-byte scan, for every placement of one
// or two set bytes in rows of 0..40 bytes and every [lo, hi) window: the word steps and their tails
// meet at every offset.
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "datethin/vision/row_scan.hpp"

namespace dv = datethin::vision;

namespace {

int naive_first(const std::vector<std::uint8_t>& row, int lo, int hi) {
  for (int x = lo; x < hi; ++x) {
    if (row[static_cast<std::size_t>(x)] != 0) return x;
  }
  return -1;
}

int naive_last(const std::vector<std::uint8_t>& row, int lo, int hi) {
  for (int x = hi - 1; x >= lo; --x) {
    if (row[static_cast<std::size_t>(x)] != 0) return x;
  }
  return -1;
}

}  // namespace

TEST(RowScan, FindsTheOutermostNonZeroBytesOfEveryWindow) {
  int checked = 0;
  for (int n = 0; n <= 40; ++n) {
    for (int a = -1; a < n; ++a) {
      for (int b = a; b < n; ++b) {
        std::vector<std::uint8_t> row(static_cast<std::size_t>(n), 0);
        if (a >= 0) row[static_cast<std::size_t>(a)] = 255;
        if (b >= 0) row[static_cast<std::size_t>(b)] = 1;  // any non-zero value counts
        for (int lo = 0; lo <= n; ++lo) {
          for (int hi = lo; hi <= n; ++hi) {
            ASSERT_EQ(dv::first_nonzero(row.data(), lo, hi), naive_first(row, lo, hi))
                << "n " << n << " set " << a << "," << b << " window " << lo << ".." << hi;
            ASSERT_EQ(dv::last_nonzero(row.data(), lo, hi), naive_last(row, lo, hi))
                << "n " << n << " set " << a << "," << b << " window " << lo << ".." << hi;
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_GT(checked, 100000);
}

TEST(RowScan, FindsTheFirstZeroByteOfEveryWindowOfAMaskRow) {
  // Mask rows (0 or 255) with one or two zero bytes among 255s.
  for (int n = 0; n <= 40; ++n) {
    for (int a = -1; a < n; ++a) {
      for (int b = a; b < n; ++b) {
        std::vector<std::uint8_t> row(static_cast<std::size_t>(n), 255);
        if (a >= 0) row[static_cast<std::size_t>(a)] = 0;
        if (b >= 0) row[static_cast<std::size_t>(b)] = 0;
        for (int lo = 0; lo <= n; ++lo) {
          for (int hi = lo; hi <= n; ++hi) {
            int expected = -1;
            for (int x = lo; x < hi && expected < 0; ++x) {
              if (row[static_cast<std::size_t>(x)] == 0) expected = x;
            }
            ASSERT_EQ(dv::first_zero(row.data(), lo, hi), expected)
                << "n " << n << " zero " << a << "," << b << " window " << lo << ".." << hi;
          }
        }
      }
    }
  }
}
