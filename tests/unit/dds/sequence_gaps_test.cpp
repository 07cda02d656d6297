#include "datethin/dds/sequence_gaps.hpp"

#include <gtest/gtest.h>

using datethin::dds::SequenceGaps;

TEST(SequenceGaps, InOrderSamplesMissNothing) {
  SequenceGaps gaps;
  for (std::uint64_t n = 1; n <= 100; ++n) gaps.on_sample(7, n);
  EXPECT_EQ(gaps.missing(), 0u);
  EXPECT_EQ(gaps.take_new_missing(), 0u);
}

TEST(SequenceGaps, OverwrittenSamplesAreCountedPerWriter) {
  SequenceGaps gaps;
  // Writer 1 lost 3 and 4 (a full history overwrote them); writer 2 lost 11..19.
  for (const std::uint64_t n : {1, 2, 5, 6}) gaps.on_sample(1, n);
  for (const std::uint64_t n : {10, 20}) gaps.on_sample(2, n);
  EXPECT_EQ(gaps.missing(), 2u + 9u);
  EXPECT_EQ(gaps.take_new_missing(), 11u);
  EXPECT_EQ(gaps.take_new_missing(), 0u) << "reported once";
  gaps.on_sample(1, 9);  // 7 and 8 never came either
  EXPECT_EQ(gaps.take_new_missing(), 2u);
}

TEST(SequenceGaps, ALateSampleClosesItsGapButIsNotReportedTwice) {
  SequenceGaps gaps;
  // A keyed topic is taken instance by instance: 3 may come after 4.
  for (const std::uint64_t n : {1, 2, 4}) gaps.on_sample(1, n);
  EXPECT_EQ(gaps.take_new_missing(), 1u);
  gaps.on_sample(1, 3);
  EXPECT_EQ(gaps.missing(), 0u) << "exact once everything arrived";
  EXPECT_EQ(gaps.take_new_missing(), 0u) << "never negative";
  gaps.on_sample(1, 6);
  EXPECT_EQ(gaps.take_new_missing(), 0u) << "the new gap (5) is within what was already reported";
  gaps.on_sample(1, 8);
  EXPECT_EQ(gaps.take_new_missing(), 1u);
}

TEST(SequenceGaps, TheFirstSampleSeenStartsTheSpanAndUnstampedSamplesAreIgnored) {
  SequenceGaps gaps;
  gaps.on_sample(1, 500);  // a late joiner: earlier samples were never meant for it
  gaps.on_sample(1, 501);
  gaps.on_sample(2, 0);  // a writer that does not stamp headers
  gaps.on_sample(2, 0);
  EXPECT_EQ(gaps.missing(), 0u);
}
