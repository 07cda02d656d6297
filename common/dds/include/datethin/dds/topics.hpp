#pragma once
// Which generated type travels on which topic, with which QoS. One table for the whole stack.

#include "datethin/dds/qos.hpp"

#include "datethin.h"

#include <chrono>
#include <optional>
#include <tuple>
#include <type_traits>

namespace datethin::dds {

template <class T>
struct TopicTraits;  // specialised below for every topic type

#define DATETHIN_TOPIC(Type, Name, qos)                                                   \
  template <>                                                                             \
  struct TopicTraits<datethin_##Type> {                                                   \
    static constexpr const char* name = Name;                                             \
    static constexpr QosProfile profile = QosProfile::qos;                                \
    static const dds_topic_descriptor_t* descriptor() { return &datethin_##Type##_desc; } \
  };

DATETHIN_TOPIC(CameraFrame, "CameraFrame", sensor)
DATETHIN_TOPIC(SonarReading, "SonarReading", sensor)
DATETHIN_TOPIC(BunchTruth, "BunchTruth", task)
DATETHIN_TOPIC(TaskParameters, "TaskParameters", task)
DATETHIN_TOPIC(ThrowRequest, "ThrowRequest", task)
DATETHIN_TOPIC(MetaParameters, "MetaParameters", task)
DATETHIN_TOPIC(Trajectory, "Trajectory", task)
DATETHIN_TOPIC(TaskOutcome, "TaskOutcome", task)
DATETHIN_TOPIC(TaskCancel, "TaskCancel", command)
DATETHIN_TOPIC(ArmState, "ArmState", arm_state)
DATETHIN_TOPIC(SafetyStop, "SafetyStop", safety)
DATETHIN_TOPIC(ServiceStatus, "ServiceStatus", status)
DATETHIN_TOPIC(SimClock, "SimClock", clock)
#undef DATETHIN_TOPIC

// The field that keys a task topic's instances: what ServiceNode::retire sets to end one. A topic
// without it has no task instances to retire (retire does not compile for it).
template <class T>
struct TaskKey;
#define DATETHIN_TASK_KEY(Type, field_name)                     \
  template <>                                                   \
  struct TaskKey<datethin_##Type> {                             \
    static constexpr auto field = &datethin_##Type::field_name; \
  };
DATETHIN_TASK_KEY(BunchTruth, bunch_id)
DATETHIN_TASK_KEY(TaskParameters, task_id)
DATETHIN_TASK_KEY(ThrowRequest, task_id)
DATETHIN_TASK_KEY(MetaParameters, task_id)
DATETHIN_TASK_KEY(Trajectory, task_id)
DATETHIN_TASK_KEY(TaskOutcome, task_id)
DATETHIN_TASK_KEY(TaskCancel, task_id)
#undef DATETHIN_TASK_KEY

// What a task topic's writer does with an instance once ServiceNode::publish has published it:
// keeps it (the default), or unregisters it `unregister_after_publish` later (monotonic).
struct WriterPolicy {
  std::optional<std::chrono::nanoseconds> unregister_after_publish;
};
// A writer's policy unless its owner passes another: a TaskOutcome is final, so its instance is
// unregistered QosLimits::kOutcomeRetention after it is published (readers that missed it have
// that long to get it; keeping all would fill kTaskMaxInstances).
template <class T>
[[nodiscard]] WriterPolicy default_writer_policy() {
  if constexpr (std::is_same_v<T, datethin_TaskOutcome>) return {QosLimits::kOutcomeRetention};
  return {};
}

// Every topic type, for code that handles all of them (recorder, topic tool, JSON).
using AllTopicTypes =
    std::tuple<datethin_CameraFrame, datethin_SonarReading, datethin_BunchTruth,
               datethin_TaskParameters, datethin_ThrowRequest, datethin_MetaParameters,
               datethin_Trajectory, datethin_TaskOutcome, datethin_TaskCancel, datethin_ArmState,
               datethin_SafetyStop, datethin_ServiceStatus, datethin_SimClock>;

template <class T>
concept TopicType = requires {
  TopicTraits<T>::name;
};

}  // namespace datethin::dds
