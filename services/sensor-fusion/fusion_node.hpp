#pragma once
// The sensor-fusion node: wires FusionLogic (fusion_logic.hpp) to DDS. CameraFrame, SonarReading
// and TaskOutcome in; TaskParameters out, refusals counted in ServiceStatus with a TaskOutcome
// where a task exists, a task's TaskParameters instance disposed once its TaskOutcome is seen.
// Never reads BunchTruth.
#include "datethin/dds/node.hpp"
#include "fusion_logic.hpp"

namespace datethin::fusion {

class FusionNode {
 public:
  FusionNode(dds::ServiceNode& node, const runtime::Config& config);

 private:
  void apply(const FusionEvents& events);

  dds::ServiceNode& node_;
  FusionLogic logic_;
  const dds::Writer<datethin_TaskParameters>& parameters_;
  const dds::Writer<datethin_TaskOutcome>& outcomes_;
};

}  // namespace datethin::fusion
