#include "planner_node.hpp"

#include "datethin/dds/sample.hpp"
#include "datethin/runtime/log.hpp"
#include "datethin/runtime/task_book.hpp"

namespace datethin::planner {

PlannerNode::PlannerNode(dds::ServiceNode& node, const runtime::Config& config)
    : node_(node),
      logic_(settings_from(config)),
      trajectory_writer_(node.create_writer<datethin_Trajectory>()),
      outcome_writer_(node.create_writer<datethin_TaskOutcome>()) {
  node_.subscribe<datethin_MetaParameters>([this](const auto& s) {
    if (!node_.owns(s.data->task_id)) return;  // another planner instance's partition
    apply(logic_.on_meta(*s.data, node_.clock().now_ns()));
  });
  node_.subscribe<datethin_ArmState>(
      [this](const auto& s) { apply(logic_.on_arm_state(*s.data, node_.clock().now_ns())); });
  node_.subscribe<datethin_TaskOutcome>(
      [this](const auto& s) { apply(logic_.on_outcome(*s.data)); });
  node_.subscribe<datethin_TaskCancel>([this](const auto& s) {
    // The reserved id is refused by every instance; any other is left to its partition's.
    if (!runtime::is_reserved_task_id(s.data->task_id) && !node_.owns(s.data->task_id)) return;
    apply(logic_.on_cancel(*s.data));
  });
  // Throttled re-plans become due on the runtime clock; 20 Hz wall is finer than any sane interval.
  node_.every(std::chrono::milliseconds(50), [this] {
    apply(logic_.tick(node_.clock().now_ns()));
    node_.set_counter("tasks.open", logic_.tasks_open());
  });
  const PlannerSettings& settings = logic_.settings();
  node_.log().info("\"planner ready\" typical_thinning={} typical_throwing={} dt_s={} arm_id={}",
                   runtime::quoted(settings.typical_thinning_path),
                   runtime::quoted(settings.typical_throwing_path), settings.dt_s,
                   runtime::quoted(settings.arm_id));
}

void PlannerNode::apply(PlannerEvents events) {
  for (PlannedTrajectory& planned : events.trajectories) publish(planned);
  for (const dds::InputRefusal& r : events.rejections) node_.reject(r.input, r.refusal);
  for (const datethin_TaskOutcome& outcome : events.outcomes) {
    datethin_TaskOutcome out = outcome;
    (void)node_.publish(outcome_writer_, out);
  }
  for (const Retirement& r : events.retirements) {
    node_.retire(trajectory_writer_, r.task_id, r.grace,
                 dds::ServiceNode::Retire::dispose_and_unregister);
  }
  for (const std::string& counter : events.counters) node_.add_to_counter(counter);
  for (const LogLine& line : events.logs) runtime::write(node_.log(), line);
}

void PlannerNode::publish(PlannedTrajectory& planned) {
  datethin_Trajectory& t = planned.sample;
  dds::borrow(t.dmp.weights, planned.dmp_weights.data(), planned.dmp_weights.size());
  dds::borrow(t.waypoints, planned.waypoints.data(), planned.waypoints.size());
  if (!node_.publish(trajectory_writer_, t)) {
    apply(logic_.on_trajectory_not_written(t.task_id));
    return;
  }
  for (const std::string& counter : planned.counters) node_.add_to_counter(counter);
  node_.log().info("{}", planned.log_line);
}

}  // namespace datethin::planner
