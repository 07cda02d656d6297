#pragma once
// The fields every TaskOutcome carries whoever ends the task, filled in one place; the stage then
// adds its own (the planner's goal, the arm's errors and score). Header-only.

#include "datethin/dds/sample.hpp"

#include "datethin.h"

#include <cstdint>
#include <string_view>

namespace datethin::dds {

struct OutcomeHead {
  std::uint64_t task_id = 0;
  std::uint32_t revision = 0;
  datethin_TaskKind kind = datethin_TASK_THINNING;
  datethin_TaskStatus status = datethin_STATUS_REJECTED;
  datethin_Stage stage = datethin_STAGE_UNKNOWN;
  std::string_view reason;
  std::uint64_t bunch_id = 0;
  std::int64_t capture_time_ns = 0;
};

// The head for a task-shaped value: a MetaParameters, a Trajectory, a stage's own task record.
template <class Task>
[[nodiscard]] OutcomeHead head_of(const Task& task, datethin_TaskStatus status,
                                  datethin_Stage stage, std::string_view reason) {
  return {task.task_id, task.revision, task.kind,     status,
          stage,        reason,        task.bunch_id, task.capture_time_ns};
}

// The rest is zero: fruits_left 0 and fruits_target 0 until the stage says "not scored" (-1).
[[nodiscard]] inline datethin_TaskOutcome task_outcome(const OutcomeHead& head) {
  datethin_TaskOutcome o{};
  o.task_id = head.task_id;
  o.revision = head.revision;
  o.kind = head.kind;
  o.status = head.status;
  o.stage = head.stage;
  set_string(o.reason, head.reason);
  o.bunch_id = head.bunch_id;
  o.capture_time_ns = head.capture_time_ns;
  return o;
}

}  // namespace datethin::dds
