#include "datethin/dds/entity.hpp"

#include "datethin/dds/qos.hpp"

namespace datethin::dds {

Participant::Participant(dds_domainid_t domain_id)
    : entity_(
          check_entity(dds_create_participant(domain_id, nullptr, nullptr), "create participant")),
      domain_id_(domain_id) {}

std::string_view to_string(QosProfile profile) {
  switch (profile) {
    case QosProfile::sensor:
      return "sensor";
    case QosProfile::task:
      return "task";
    case QosProfile::command:
      return "command";
    case QosProfile::arm_state:
      return "arm-state";
    case QosProfile::safety:
      return "safety";
    case QosProfile::status:
      return "status";
    case QosProfile::clock:
      return "clock";
  }
  return "?";
}

namespace {
dds_duration_t ns(std::chrono::nanoseconds d) {
  return static_cast<dds_duration_t>(d.count());
}

void common(dds_qos_t* q, QosProfile profile) {
  switch (profile) {
    case QosProfile::sensor:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, ns(QosLimits::kMaxBlocking));
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, QosLimits::kSensorDepth);
      break;
    case QosProfile::task:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, ns(QosLimits::kMaxBlocking));
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      // Bounded memory: one sample per task, a bounded number of tasks in flight. A writer
      // disposes an instance once its TaskOutcome is seen.
      dds_qset_resource_limits(q, QosLimits::kTaskMaxInstances, QosLimits::kTaskMaxInstances, 1);
      break;
    case QosProfile::command:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, ns(QosLimits::kMaxBlocking));
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_resource_limits(q, QosLimits::kTaskMaxInstances, QosLimits::kTaskMaxInstances, 1);
      break;
    case QosProfile::arm_state:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_deadline(q, ns(QosLimits::kArmStateDeadline));
      break;
    case QosProfile::safety:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, ns(QosLimits::kMaxBlocking));
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case QosProfile::status:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, ns(QosLimits::kMaxBlocking));
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, ns(QosLimits::kStatusLease));
      break;
    case QosProfile::clock:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
  }
}
}  // namespace

Qos topic_qos(QosProfile profile) {
  Qos q;
  common(q.get(), profile);
  return q;
}

Qos writer_qos(QosProfile profile) {
  Qos q;
  common(q.get(), profile);
  // Samples written and then the writer deleted are still delivered (clean shutdown).
  dds_qset_writer_data_lifecycle(q.get(), profile != QosProfile::task);
  // Every writer offers automatic liveliness with the status lease: readers see a killed process's
  // writers not alive within kStatusLease, not only when its participant's lease (10 s) runs out.
  dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, ns(QosLimits::kStatusLease));
  return q;
}

Qos reader_qos(QosProfile profile) {
  Qos q;
  common(q.get(), profile);
  if (profile == QosProfile::arm_state) {
    // A reader asks for no more than twice the writer's promise: silence beyond it is a fault.
    dds_qset_deadline(q.get(), ns(2 * QosLimits::kArmStateDeadline));
  }
  return q;
}

}  // namespace datethin::dds
