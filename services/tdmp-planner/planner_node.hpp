#pragma once
// tdmp-planner's node: MetaParameters and the latest ArmState in, Trajectory out; rejections as
// TaskOutcome (STAGE_PLANNER). Only the DDS wiring: the policy is PlannerLogic
// (planner_policy.hpp), the rules planner_logic.hpp and common/motion.

#include "planner_policy.hpp"

#include "datethin/dds/node.hpp"
#include "datethin/runtime/config.hpp"

namespace datethin::planner {

class PlannerNode {
 public:
  PlannerNode(dds::ServiceNode& node, const runtime::Config& config);

 private:
  // Publishes, refuses, retires, counts and logs what one call of the logic asks for.
  void apply(PlannerEvents events);
  // Points the sample's sequences at `planned`'s buffers and writes it.
  void publish(PlannedTrajectory& planned);

  dds::ServiceNode& node_;
  PlannerLogic logic_;

  const dds::Writer<datethin_Trajectory>& trajectory_writer_;
  const dds::Writer<datethin_TaskOutcome>& outcome_writer_;
};

}  // namespace datethin::planner
