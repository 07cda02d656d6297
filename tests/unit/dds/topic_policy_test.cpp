// The per-topic data ServiceNode reads instead of branching on types: which field keys a task
// topic's instances, and what a writer does with an instance after publishing it.
#include "datethin/dds/topics.hpp"

#include <gtest/gtest.h>

namespace datethin::dds {
namespace {

TEST(WriterPolicy, AnOutcomeIsUnregisteredAfterTheRetention) {
  EXPECT_EQ(default_writer_policy<datethin_TaskOutcome>().unregister_after_publish,
            std::chrono::nanoseconds(QosLimits::kOutcomeRetention));
}

TEST(WriterPolicy, OtherTaskTopicsKeepTheirInstances) {
  EXPECT_FALSE(default_writer_policy<datethin_TaskParameters>().unregister_after_publish);
  EXPECT_FALSE(default_writer_policy<datethin_Trajectory>().unregister_after_publish);
}

TEST(TaskKey, BunchTruthIsKeyedByTheBunch) {
  datethin_BunchTruth truth{};
  truth.*TaskKey<datethin_BunchTruth>::field = 42;
  EXPECT_EQ(truth.bunch_id, 42U);
}

TEST(TaskKey, TaskTopicsAreKeyedByTheTask) {
  datethin_Trajectory trajectory{};
  trajectory.*TaskKey<datethin_Trajectory>::field = 7;
  EXPECT_EQ(trajectory.task_id, 7U);
}

}  // namespace
}  // namespace datethin::dds
