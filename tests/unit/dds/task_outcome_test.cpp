#include "datethin/dds/task_outcome.hpp"

#include <gtest/gtest.h>

#include <string>

namespace dds = datethin::dds;

namespace {
datethin_MetaParameters meta_parameters() {
  datethin_MetaParameters m{};
  m.task_id = 41;
  m.revision = 3;
  m.kind = datethin_TASK_THROWING;
  m.bunch_id = 7;
  m.capture_time_ns = 123456789;
  return m;
}
}  // namespace

TEST(TaskOutcome, CarriesTheHeadAndLeavesTheRestZero) {
  const datethin_TaskOutcome o = dds::task_outcome({.task_id = 5,
                                                    .revision = 2,
                                                    .kind = datethin_TASK_THINNING,
                                                    .status = datethin_STATUS_FAILED,
                                                    .stage = datethin_STAGE_GENERATOR,
                                                    .reason = "no frame",
                                                    .bunch_id = 9,
                                                    .capture_time_ns = 11});
  EXPECT_EQ(o.task_id, 5u);
  EXPECT_EQ(o.revision, 2u);
  EXPECT_EQ(o.kind, datethin_TASK_THINNING);
  EXPECT_EQ(o.status, datethin_STATUS_FAILED);
  EXPECT_EQ(o.stage, datethin_STAGE_GENERATOR);
  EXPECT_EQ(std::string(dds::get_string(o.reason)), "no frame");
  EXPECT_EQ(o.bunch_id, 9u);
  EXPECT_EQ(o.capture_time_ns, 11);
  EXPECT_EQ(o.fruits_left, 0);
  EXPECT_EQ(o.duration_s, 0.0);
}

TEST(TaskOutcome, HeadOfATaskSampleTakesItsIds) {
  const dds::OutcomeHead head = dds::head_of(meta_parameters(), datethin_STATUS_REJECTED,
                                             datethin_STAGE_PLANNER, "outside the workspace");
  EXPECT_EQ(head.task_id, 41u);
  EXPECT_EQ(head.revision, 3u);
  EXPECT_EQ(head.kind, datethin_TASK_THROWING);
  EXPECT_EQ(head.status, datethin_STATUS_REJECTED);
  EXPECT_EQ(head.stage, datethin_STAGE_PLANNER);
  EXPECT_EQ(head.reason, "outside the workspace");
  EXPECT_EQ(head.bunch_id, 7u);
  EXPECT_EQ(head.capture_time_ns, 123456789);
}

TEST(TaskOutcome, AReasonLongerThanTheFieldIsCut) {
  const std::string reason(4096, 'x');
  const datethin_TaskOutcome o = dds::task_outcome({.reason = reason});
  EXPECT_EQ(dds::get_string(o.reason).size(), sizeof(o.reason) - 1);
}
