// Scale-out partitions: every task id is owned by exactly one of N instances, evenly.
#include "datethin/runtime/partition.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

using datethin::runtime::Partition;

TEST(Partition, EveryTaskHasExactlyOneOwner) {
  for (std::uint32_t n : {1U, 2U, 3U, 7U}) {
    std::vector<int> per_instance(n, 0);
    for (std::uint64_t id = 1; id <= 3000; ++id) {
      int owners = 0;
      for (std::uint32_t k = 1; k <= n; ++k) {
        if (Partition{k, n}.owns(id)) {
          ++owners;
          ++per_instance[k - 1];
        }
      }
      ASSERT_EQ(owners, 1) << "task " << id << " with " << n << " instances";
    }
    for (const int count : per_instance)
      EXPECT_NEAR(count, 3000.0 / n, 0.15 * 3000.0 / n) << "uneven with " << n;
  }
}

TEST(Partition, LiveFeedIdsSpreadToo) {
  // Live-feed ids: bit 63, a camera hash, the frame sequence; consecutive frames of one camera.
  int first = 0;
  for (std::uint64_t seq = 0; seq < 999; ++seq)
    first += Partition{1, 3}.owns((1ULL << 63U) | (0xABCDEFULL << 39U) | seq);
  EXPECT_NEAR(first, 333, 60);
}

TEST(Partition, ParsesKOfNAndRefusesTheRest) {
  const Partition p = Partition::parse("2/3");
  EXPECT_EQ(p.index, 2U);
  EXPECT_EQ(p.count, 3U);
  EXPECT_EQ(p.to_string(), "2/3");
  EXPECT_TRUE(Partition::parse("1/1").all());
  for (const char* bad : {"", "3", "0/3", "4/3", "a/3", "1/", "/3", "1/3x", "1/2000", "-1/3"}) {
    EXPECT_THROW((void)Partition::parse(bad), std::invalid_argument) << bad;
  }
}
