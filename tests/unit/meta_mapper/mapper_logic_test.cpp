// meta-mapper's logic without DDS (MapperLogic): the revision verdicts of each task kind, the
// checks before the mapping with their REJECTED outcomes, the mapped MetaParameters, the
// out-of-domain warning, and the end of a task retiring its MetaParameters instance.
#include "mapper_logic.hpp"

#include "test_models.hpp"

#include "datethin/dds/sample.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using datethin::dds::get_string;
using namespace datethin::mapper;
using testing::Contains;
using testing::ElementsAre;
using testing::HasSubstr;
using testing::IsEmpty;

class MapperLogicTest : public testing::Test {
 protected:
  MapperLogicTest()
      : logic_(test_models::registry_with(test_models::half_fruitlet_load_model()), {}) {}

  // A thinning task the model maps to L = FL / 2 = 30 cm.
  static datethin_TaskParameters task(std::uint64_t id, std::uint32_t revision = 1) {
    datethin_TaskParameters t{};
    t.task_id = id;
    t.revision = revision;
    t.kind = datethin_TASK_THINNING;
    t.bunch_id = id;
    t.whorl = datethin_WHORL_1;
    t.epoch = datethin_EPOCH_1;
    t.fruitlet_load = 60;
    t.spikelet_length_cm = 40;
    t.spikelet_width_cm = 20;
    t.spikelet_angle_deg = 30;
    t.first_fruitlet_distance_cm = 12;
    t.range_m = 1.5;
    t.bundling_point_m = {1.2, 0.1, 1.6};
    const Eigen::Quaterniond q = test_models::camera_facing_plus_x();
    t.camera_pose.orientation = {q.w(), q.x(), q.y(), q.z()};
    return t;
  }

  static datethin_TaskOutcome outcome(std::uint64_t id) {
    datethin_TaskOutcome o{};
    o.task_id = id;
    o.kind = datethin_TASK_THINNING;
    o.status = datethin_STATUS_DONE;
    return o;
  }

  MapperLogic logic_;
};

TEST_F(MapperLogicTest, AMappedTaskGivesMetaParametersWithTheModelsLength) {
  const MapperEvents e = logic_.on_task(task(7));
  ASSERT_EQ(e.meta.size(), 1U);
  EXPECT_EQ(e.meta[0].task_id, 7U);
  EXPECT_EQ(e.meta[0].bunch_id, 7U);
  EXPECT_NEAR(e.meta[0].remaining_length_cm, 30.0, 1e-4);
  EXPECT_EQ(get_string(e.meta[0].model_id), "thinning_w1_e1.json");
  EXPECT_TRUE(e.meta[0].in_domain);
  EXPECT_THAT(e.rejections, IsEmpty());
}

TEST_F(MapperLogicTest, ATaskOutsideTheTrainingRangesIsMappedCountedAndLogged) {
  datethin_TaskParameters t = task(7);
  t.fruitlet_load = 150;
  const MapperEvents e = logic_.on_task(t);
  ASSERT_EQ(e.meta.size(), 1U);
  EXPECT_FALSE(e.meta[0].in_domain);
  EXPECT_THAT(e.counters, ElementsAre("out_of_domain"));
  ASSERT_EQ(e.log.size(), 1U);
  EXPECT_THAT(e.log[0].text, HasSubstr("outside the training ranges\" task_id=7 inputs=FL"));
}

TEST_F(MapperLogicTest, ADuplicateRevisionIsRefusedWithoutAnOutcome) {
  (void)logic_.on_task(task(7));
  const MapperEvents e = logic_.on_task(task(7));
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].refusal.counter(), "duplicate_revisions");
  EXPECT_FALSE(e.rejections[0].outcome.has_value());
  EXPECT_THAT(e.meta, IsEmpty());
}

TEST_F(MapperLogicTest, AStaleRevisionIsRefusedWithoutAnOutcome) {
  (void)logic_.on_task(task(7, 3));
  const MapperEvents e = logic_.on_task(task(7, 2));
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].refusal.counter(), "stale_revisions");
}

TEST_F(MapperLogicTest, TheReservedTaskIdIsRefusedWithoutAnOutcome) {
  const MapperEvents e = logic_.on_task(task(0));
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_THAT(e.rejections[0].refusal.reason(), HasSubstr("task_id 0 is reserved"));
  EXPECT_FALSE(e.rejections[0].outcome.has_value());
}

TEST_F(MapperLogicTest, ANonFiniteFieldIsRejectedWithAnOutcome) {
  datethin_TaskParameters t = task(7);
  t.spikelet_width_cm = std::nan("");
  const MapperEvents e = logic_.on_task(t);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].input, "TaskParameters");
  EXPECT_EQ(e.rejections[0].refusal.reason(), "task 7 revision 1: spikelet_width_cm is not finite");
  ASSERT_TRUE(e.rejections[0].outcome.has_value());
  EXPECT_EQ(e.rejections[0].outcome->status, datethin_STATUS_REJECTED);
  EXPECT_EQ(e.rejections[0].outcome->stage, datethin_STAGE_MAPPER);
  EXPECT_EQ(get_string(e.rejections[0].outcome->reason), "spikelet_width_cm is not finite");
}

TEST_F(MapperLogicTest, AThrowAsTaskParametersIsRejected) {
  datethin_TaskParameters t = task(7);
  t.kind = datethin_TASK_THROWING;
  const MapperEvents e = logic_.on_task(t);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_THAT(e.rejections[0].refusal.reason(), HasSubstr("throws come as ThrowRequest"));
  ASSERT_TRUE(e.rejections[0].outcome.has_value());
  EXPECT_EQ(e.rejections[0].outcome->kind, datethin_TASK_THROWING);
}

TEST_F(MapperLogicTest, ATaskWithoutAModelIsRejected) {
  datethin_TaskParameters t = task(7);
  t.whorl = datethin_WHORL_2;
  const MapperEvents e = logic_.on_task(t);
  ASSERT_EQ(e.rejections.size(), 1U);
  ASSERT_TRUE(e.rejections[0].outcome.has_value());
  EXPECT_EQ(e.rejections[0].outcome->status, datethin_STATUS_REJECTED);
  EXPECT_THAT(e.meta, IsEmpty());
}

TEST_F(MapperLogicTest, AThrowRequestWithoutAThrowingModelIsRejected) {
  datethin_ThrowRequest r{};
  r.task_id = 9;
  r.revision = 1;
  r.landing_radius_m = 2.0;
  r.landing_angle_deg = 10.0;
  const MapperEvents e = logic_.on_throw(r);
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_EQ(e.rejections[0].input, "ThrowRequest");
  ASSERT_TRUE(e.rejections[0].outcome.has_value());
  EXPECT_EQ(e.rejections[0].outcome->kind, datethin_TASK_THROWING);
}

TEST_F(MapperLogicTest, AnOutcomeRetiresTheWrittenMetaParametersOnce) {
  (void)logic_.on_task(task(7));
  logic_.on_meta_written(7);
  EXPECT_THAT(logic_.on_outcome(outcome(7)).retired, ElementsAre(7U));
  EXPECT_THAT(logic_.on_outcome(outcome(7)).retired, IsEmpty());
}

TEST_F(MapperLogicTest, AnOutcomeOfATaskNeverWrittenRetiresNothing) {
  (void)logic_.on_task(task(7));
  EXPECT_THAT(logic_.on_outcome(outcome(7)).retired, IsEmpty());
}

TEST_F(MapperLogicTest, ARevisionAfterTheOutcomeIsRefusedAsEnded) {
  (void)logic_.on_task(task(7));
  (void)logic_.on_outcome(outcome(7));
  const MapperEvents e = logic_.on_task(task(7, 2));
  ASSERT_EQ(e.rejections.size(), 1U);
  EXPECT_THAT(e.rejections[0].refusal.reason(), HasSubstr("already ended"));
  EXPECT_THAT(e.meta, IsEmpty());
}

TEST_F(MapperLogicTest, AThrowingOutcomeDoesNotEndTheThinningTaskOfTheSameId) {
  (void)logic_.on_task(task(7));
  datethin_TaskOutcome o = outcome(7);
  o.kind = datethin_TASK_THROWING;
  (void)logic_.on_outcome(o);
  EXPECT_THAT(logic_.on_task(task(7, 2)).meta,
              Contains(testing::Field(&datethin_MetaParameters::revision, 2U)));
}

}  // namespace
