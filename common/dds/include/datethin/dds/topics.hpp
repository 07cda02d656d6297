#pragma once
// Which generated type travels on which topic, with which QoS. One table for the whole stack.

#include "datethin/dds/qos.hpp"

#include "datethin.h"

#include <tuple>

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
