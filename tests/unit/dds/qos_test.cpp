#include "datethin/dds/qos.hpp"
#include "datethin/dds/topics.hpp"

#include <gtest/gtest.h>

using namespace datethin::dds;

namespace {
dds_reliability_kind_t reliability(const Qos& q) {
  dds_reliability_kind_t kind{};
  dds_duration_t blocking = 0;
  EXPECT_TRUE(dds_qget_reliability(q.get(), &kind, &blocking));
  return kind;
}
dds_durability_kind_t durability(const Qos& q) {
  dds_durability_kind_t kind{};
  EXPECT_TRUE(dds_qget_durability(q.get(), &kind));
  return kind;
}
}  // namespace

TEST(Qos, TaskTopicsAreReliableTransientLocalKeepLastOne) {
  const auto q = writer_qos(TopicTraits<datethin_TaskParameters>::profile);
  EXPECT_EQ(reliability(q), DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(durability(q), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_history_kind_t kind{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(q.get(), &kind, &depth));
  EXPECT_EQ(kind, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1);
  int32_t max_samples = 0, max_instances = 0, per_instance = 0;
  ASSERT_TRUE(dds_qget_resource_limits(q.get(), &max_samples, &max_instances, &per_instance));
  EXPECT_EQ(max_instances, QosLimits::kTaskMaxInstances);
  EXPECT_EQ(per_instance, 1);
}

TEST(Qos, ArmStateIsBestEffortWithDeadline) {
  const auto w = writer_qos(QosProfile::arm_state);
  const auto r = reader_qos(QosProfile::arm_state);
  EXPECT_EQ(reliability(w), DDS_RELIABILITY_BEST_EFFORT);
  dds_duration_t offered = 0, requested = 0;
  ASSERT_TRUE(dds_qget_deadline(w.get(), &offered));
  ASSERT_TRUE(dds_qget_deadline(r.get(), &requested));
  EXPECT_GT(offered, 0);
  EXPECT_LE(offered, requested);  // request-offered compatible
}

TEST(Qos, SafetyAndStatusSurviveLateJoiners) {
  EXPECT_EQ(durability(writer_qos(QosProfile::safety)), DDS_DURABILITY_TRANSIENT_LOCAL);
  EXPECT_EQ(durability(writer_qos(QosProfile::status)), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_liveliness_kind_t kind{};
  dds_duration_t lease = 0;
  ASSERT_TRUE(dds_qget_liveliness(reader_qos(QosProfile::status).get(), &kind, &lease));
  EXPECT_EQ(kind, DDS_LIVELINESS_AUTOMATIC);
  EXPECT_EQ(reliability(writer_qos(QosProfile::sensor)), DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(reliability(writer_qos(QosProfile::clock)), DDS_RELIABILITY_BEST_EFFORT);
}

TEST(Qos, EveryWriterOffersAutomaticLivelinessWithTheStatusLease) {
  // So a killed process's writers are not alive for readers within the lease (docs/services.md).
  for (auto p : {QosProfile::sensor, QosProfile::task, QosProfile::command, QosProfile::arm_state,
                 QosProfile::safety, QosProfile::status, QosProfile::clock}) {
    dds_liveliness_kind_t kind{};
    dds_duration_t lease = 0;
    ASSERT_TRUE(dds_qget_liveliness(writer_qos(p).get(), &kind, &lease)) << to_string(p);
    EXPECT_EQ(kind, DDS_LIVELINESS_AUTOMATIC) << to_string(p);
    EXPECT_EQ(lease, std::chrono::nanoseconds(QosLimits::kStatusLease).count()) << to_string(p);
  }
}

TEST(Qos, EveryProfileHasAName) {
  for (auto p : {QosProfile::sensor, QosProfile::task, QosProfile::command, QosProfile::arm_state,
                 QosProfile::safety, QosProfile::status, QosProfile::clock}) {
    EXPECT_NE(to_string(p), "?");
  }
}
