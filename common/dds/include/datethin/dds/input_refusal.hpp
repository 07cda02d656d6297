#pragma once
// A refused input sample as a service's logic hands it to its node, one shape for every service:
// ServiceNode::reject logs it, sets last_error and counts it under Refusal::counter; a TaskOutcome
// goes with it when the refusal ends a task right there (sensor-fusion's REJECTED outcome).

#include "datethin/runtime/refusal.hpp"
#include "datethin/runtime/task_book.hpp"

#include "datethin.h"

#include <cstdint>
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

// The refusal of a sample of `input` that names the reserved task id 0 (nullopt for any other id).
[[nodiscard]] inline std::optional<InputRefusal> reserved_id_refusal(std::string input,
                                                                     std::uint64_t task_id,
                                                                     runtime::Stage stage) {
  if (!runtime::is_reserved_task_id(task_id)) return std::nullopt;
  return InputRefusal(std::move(input), runtime::reserved_task_id_refusal(stage));
}

}  // namespace datethin::dds
