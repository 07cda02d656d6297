#include "fusion_node.hpp"

#include "datethin/runtime/clock.hpp"

namespace datethin::fusion {

FusionNode::FusionNode(dds::ServiceNode& node, const runtime::Config& config)
    : node_(node),
      logic_(fusion_config(config)),
      parameters_(node.create_writer<datethin_TaskParameters>()),
      outcomes_(node.create_writer<datethin_TaskOutcome>()) {
  // Scale-out: frames of another partition's tasks are left to that instance; readings without a
  // bunch id (a live feed) pair by time, so every instance keeps them.
  node_.subscribe<datethin_CameraFrame>([this](const auto& s) {
    if (!node_.owns(task_id_of(*s.data))) return;
    apply(logic_.on_frame(*s.data, runtime::monotonic_now_ns()));
  });
  node_.subscribe<datethin_SonarReading>([this](const auto& s) {
    if (s.data->bunch_id != 0 && !node_.owns(s.data->bunch_id)) return;
    apply(logic_.on_sonar(*s.data, runtime::monotonic_now_ns()));
  });
  node_.subscribe<datethin_TaskOutcome>(
      [this](const auto& s) { apply(logic_.on_outcome(*s.data, runtime::monotonic_now_ns())); });
  node_.every(std::chrono::milliseconds(50), [this] {
    apply(logic_.tick(runtime::monotonic_now_ns()));
    node_.set_counter("pending_frames", logic_.pending_frames());
    node_.set_counter("tasks_in_flight", logic_.tasks_in_flight());
  });
  node_.set_state(datethin_SERVICE_RUNNING);
}

void FusionNode::apply(const FusionEvents& events) {
  for (const datethin_TaskParameters& p : events.parameters) {
    datethin_TaskParameters out = p;
    node_.publish(parameters_, out);
    node_.log().debug(
        "task {} revision {}: LS {:.1f} cm WS {:.1f} cm AS {:.1f} deg FD {:.1f} cm flags {}",
        p.task_id, p.revision, p.spikelet_length_cm, p.spikelet_width_cm, p.spikelet_angle_deg,
        p.first_fruitlet_distance_cm, p.quality_flags);
  }
  for (const dds::InputRefusal& r : events.rejections) {
    node_.reject(r.input, r.refusal);
    if (r.outcome) {
      datethin_TaskOutcome out = *r.outcome;
      node_.publish(outcomes_, out);
    }
  }
  for (const std::uint64_t id : events.disposed) {
    node_.retire(parameters_, id, dds::QosLimits::kRetireGrace,
                 dds::ServiceNode::Retire::dispose_and_unregister);
  }
}

}  // namespace datethin::fusion
