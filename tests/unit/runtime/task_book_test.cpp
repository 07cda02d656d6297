#include "datethin/runtime/task_book.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace datethin::runtime {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

class TaskBookTest : public ::testing::Test {
 protected:
  TaskBook<> book_{3};
};

TEST_F(TaskBookTest, FirstSampleIsNew) {
  EXPECT_EQ(book_.offer(7, 1), RevisionVerdict::first);
  EXPECT_TRUE(book_.is_open(7));
  EXPECT_EQ(book_.newest(7), 1U);
}

TEST_F(TaskBookTest, HigherRevisionIsNewerAndRecorded) {
  book_.offer(7, 1);
  EXPECT_EQ(book_.offer(7, 3), RevisionVerdict::newer);
  EXPECT_EQ(book_.newest(7), 3U);
}

TEST_F(TaskBookTest, SameRevisionIsDuplicate) {
  book_.offer(7, 2);
  EXPECT_EQ(book_.offer(7, 2), RevisionVerdict::duplicate);
}

TEST_F(TaskBookTest, LowerRevisionIsStaleAndNotRecorded) {
  book_.offer(7, 3);
  EXPECT_EQ(book_.offer(7, 2), RevisionVerdict::stale);
  EXPECT_EQ(book_.newest(7), 3U);
}

TEST_F(TaskBookTest, VerdictDoesNotRecord) {
  EXPECT_EQ(book_.verdict(7, 1), RevisionVerdict::first);
  EXPECT_FALSE(book_.is_open(7));
}

TEST_F(TaskBookTest, EndedTaskRefusesEveryLaterRevision) {
  book_.offer(7, 1);
  book_.end(7);
  EXPECT_FALSE(book_.is_open(7));
  EXPECT_EQ(book_.offer(7, 9), RevisionVerdict::ended);
}

TEST_F(TaskBookTest, ForgottenTaskStartsOverWithoutBeingEnded) {
  book_.offer(7, 4);
  book_.forget(7);
  EXPECT_FALSE(book_.is_open(7));
  EXPECT_EQ(book_.offer(7, 1), RevisionVerdict::first);
}

TEST_F(TaskBookTest, CancelOfOpenTaskLeavesTheEndToTheCaller) {
  book_.offer(7, 1);
  EXPECT_TRUE(book_.cancel(7));
  EXPECT_TRUE(book_.is_open(7));
}

TEST_F(TaskBookTest, CancelBeforeFirstSampleMakesItCancelled) {
  EXPECT_FALSE(book_.cancel(7));
  EXPECT_EQ(book_.offer(7, 1), RevisionVerdict::cancelled);
  EXPECT_FALSE(book_.is_open(7));
}

TEST_F(TaskBookTest, EndingACancelledTaskMakesLaterSamplesEnded) {
  book_.cancel(7);
  book_.end(7);
  EXPECT_EQ(book_.offer(7, 1), RevisionVerdict::ended);
}

TEST_F(TaskBookTest, CancelOfEndedTaskIsNotRemembered) {
  book_.offer(7, 1);
  book_.end(7);
  EXPECT_FALSE(book_.cancel(7));
  EXPECT_EQ(book_.verdict(7, 2), RevisionVerdict::ended);
}

TEST_F(TaskBookTest, OpenTasksKeepTheirArrivalOrderAcrossRevisions) {
  book_.offer(5, 1);
  book_.offer(6, 1);
  book_.offer(5, 2);
  EXPECT_THAT(book_.open_ids(), ElementsAre(5, 6));
}

TEST_F(TaskBookTest, OldestOpenTaskIsForgottenBeyondCapacity) {
  for (std::uint64_t id = 1; id <= 4; ++id) book_.offer(id, 1);
  EXPECT_THAT(book_.open_ids(), ElementsAre(2, 3, 4));
  EXPECT_EQ(book_.verdict(1, 1), RevisionVerdict::first);
}

TEST_F(TaskBookTest, OldestEndedTaskIsForgottenBeyondCapacity) {
  for (std::uint64_t id = 1; id <= 4; ++id) book_.end(id);
  EXPECT_EQ(book_.verdict(1, 1), RevisionVerdict::first);
  EXPECT_EQ(book_.verdict(4, 1), RevisionVerdict::ended);
}

TEST_F(TaskBookTest, EarlyCancelsAreBounded) {
  for (std::uint64_t id = 1; id <= 4; ++id) book_.cancel(id);
  EXPECT_EQ(book_.verdict(1, 1), RevisionVerdict::first);
  EXPECT_EQ(book_.verdict(4, 1), RevisionVerdict::cancelled);
}

TEST(TaskBookPayload, KeepsWhatTheStageRecordsAcrossRevisions) {
  TaskBook<std::uint32_t, int> book;
  book.record(7, 1) = 42;
  book.record(7, 2);
  ASSERT_NE(book.payload(7), nullptr);
  EXPECT_EQ(*book.payload(7), 42);
}

TEST(TaskBookOrder, CaptureTimeOrdersSamples) {
  TaskBook<std::int64_t> book;
  book.offer(7, 1'000'000'000);
  EXPECT_EQ(book.verdict(7, 999'999'999), RevisionVerdict::stale);
}

TEST(ReservedTaskId, ZeroIsReserved) {
  EXPECT_TRUE(is_reserved_task_id(0));
  EXPECT_FALSE(is_reserved_task_id(1));
  EXPECT_THAT(std::string(kReservedTaskIdReason), HasSubstr("ArmState"));
}

TEST(RevisionRefusal, StaleNamesTheNewestAndIsCounted) {
  const auto r = revision_refusal(Stage::planner, RevisionVerdict::stale, 7, 2, 3U);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason(), "stale revision 2 of task 7 (newest 3)");
  EXPECT_EQ(r->counter(), "stale_revisions");
  EXPECT_EQ(r->stage(), Stage::planner);
  EXPECT_EQ(r->code(), RefusalCode::stale_revision);
}

TEST(RevisionRefusal, DuplicateIsCounted) {
  const auto r = revision_refusal(Stage::planner, RevisionVerdict::duplicate, 7, 3, 3U);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->reason(), "duplicate revision 3 of task 7");
  EXPECT_EQ(r->counter(), "duplicate_revisions");
  EXPECT_EQ(r->code(), RefusalCode::duplicate_revision);
}

TEST(RevisionRefusal, EndedIsRefusedUncounted) {
  const auto r = revision_refusal(Stage::planner, RevisionVerdict::ended, 7, 3, std::nullopt);
  ASSERT_TRUE(r);
  EXPECT_THAT(r->reason(), HasSubstr("already ended"));
  EXPECT_TRUE(r->counter().empty());
  EXPECT_EQ(r->code(), RefusalCode::task_ended);
}

TEST(RevisionRefusal, AcceptedAndCancelledAreTheStagesToAnswer) {
  EXPECT_FALSE(revision_refusal(Stage::planner, RevisionVerdict::first, 7, 1, std::nullopt));
  EXPECT_FALSE(revision_refusal(Stage::planner, RevisionVerdict::newer, 7, 2, 1U));
  EXPECT_FALSE(revision_refusal(Stage::planner, RevisionVerdict::cancelled, 7, 1, std::nullopt));
}

}  // namespace
}  // namespace datethin::runtime
