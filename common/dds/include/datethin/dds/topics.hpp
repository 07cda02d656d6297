#pragma once
// Which generated type travels on which topic, with which QoS. One table for the whole stack.

#include "datethin/dds/qos.hpp"

#include "datethin.h"

#include <tuple>

namespace datethin::dds {

template <class T>
struct TopicTraits;  // specialised below for every topic type

#define DATETHIN_TOPIC(Type, Name, Profile)                                               \
  template <>                                                                             \
  struct TopicTraits<datethin_##Type> {                                                   \
    static constexpr const char* name = Name;                                             \
    static constexpr QosProfile profile = QosProfile::Profile;                            \
    static const dds_topic_descriptor_t* descriptor() { return &datethin_##Type##_desc; } \
  };

DATETHIN_TOPIC(CameraFrame, "CameraFrame", Sensor)
DATETHIN_TOPIC(SonarReading, "SonarReading", Sensor)
DATETHIN_TOPIC(BunchTruth, "BunchTruth", Task)
DATETHIN_TOPIC(TaskParameters, "TaskParameters", Task)
DATETHIN_TOPIC(ThrowRequest, "ThrowRequest", Task)
DATETHIN_TOPIC(MetaParameters, "MetaParameters", Task)
DATETHIN_TOPIC(Trajectory, "Trajectory", Task)
DATETHIN_TOPIC(TaskOutcome, "TaskOutcome", Task)
DATETHIN_TOPIC(TaskCancel, "TaskCancel", Command)
DATETHIN_TOPIC(ArmState, "ArmState", ArmState)
DATETHIN_TOPIC(SafetyStop, "SafetyStop", Safety)
DATETHIN_TOPIC(ServiceStatus, "ServiceStatus", Status)
DATETHIN_TOPIC(SimClock, "SimClock", Clock)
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
