#pragma once
// A refused input sample as a service's logic hands it to its node, one shape for every service:
// ServiceNode::reject logs it, sets last_error and counts it under Refusal::counter; a TaskOutcome
// goes with it when the refusal ends a task right there (sensor-fusion's REJECTED outcome).

#include "datethin/runtime/refusal.hpp"

#include "datethin.h"

#include <optional>
#include <string>
#include <utility>

namespace datethin::dds {

struct InputRefusal {
  InputRefusal(std::string input_topic, runtime::Refusal why,
               std::optional<datethin_TaskOutcome> task_outcome = std::nullopt)
      : input(std::move(input_topic)), refusal(std::move(why)), outcome(task_outcome) {}

  std::string input;  // the topic it came on: "Trajectory", "CameraFrame"
  runtime::Refusal refusal;
  std::optional<datethin_TaskOutcome> outcome;  // published after the refusal when set
};

}  // namespace datethin::dds
