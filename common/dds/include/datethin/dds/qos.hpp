#pragma once
// The QoS of every topic, named in one place (DESIGN.md section 3).

#include "datethin/dds/entity.hpp"

#include <chrono>
#include <string_view>

namespace datethin::dds {

enum class QosProfile {
  sensor,   // CameraFrame, SonarReading: reliable, keep-last small depth, volatile
  task,     // task topics: reliable, transient-local, keep-last 1 per instance, resource limits
  command,  // TaskCancel: reliable, keep-last per instance, transient-local so late joiners see it
  arm_state,  // best-effort, keep-last 1, deadline (the planner's watchdog)
  safety,     // SafetyStop: reliable, transient-local, keep-last 1
  status,     // ServiceStatus: reliable, transient-local, keep-last 1, automatic liveliness
  clock,      // SimClock: best-effort, keep-last 1
};

std::string_view to_string(QosProfile profile);

// Tunables of the profiles, in one place.
struct QosLimits {
  // A quarter second of camera at 60 frames/s: a reader busy for that long (a recorder's disk
  // write, a loaded 2-core machine) still gets every frame; beyond it, frames are overwritten and
  // counted from the sequence numbers (SequenceGaps). 4 lost 1-2 of 300 frames at 60/s.
  static constexpr int kSensorDepth = 16;
  static constexpr int kTaskMaxInstances = 4096;  // tasks in flight per writer/reader
  // How long a finished task's instances stay after its TaskOutcome (ServiceNode::retire): the
  // intermediate topics' a short grace for retransmissions, the outcome itself long enough for a
  // restarted service to learn from it which tasks are over. At 100 tasks/s well under
  // kTaskMaxInstances per reader.
  static constexpr std::chrono::seconds kRetireGrace{2};
  static constexpr std::chrono::seconds kOutcomeRetention{20};
  static constexpr std::chrono::milliseconds kArmStateDeadline{500};
  static constexpr std::chrono::milliseconds kStatusLease{3000};
  static constexpr std::chrono::seconds kMaxBlocking{1};
};

[[nodiscard]] Qos topic_qos(QosProfile profile);
[[nodiscard]] Qos writer_qos(QosProfile profile);
[[nodiscard]] Qos reader_qos(QosProfile profile);

}  // namespace datethin::dds
