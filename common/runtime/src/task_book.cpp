#include "datethin/runtime/task_book.hpp"

namespace datethin::runtime {

Refusal reserved_task_id_refusal(Stage stage) {
  return {stage, RefusalCode::reserved_id, std::string(kReservedTaskIdReason)};
}

std::optional<Refusal> revision_refusal(Stage stage, RevisionVerdict verdict, std::uint64_t task_id,
                                        std::uint32_t revision,
                                        std::optional<std::uint32_t> newest) {
  const std::string of_task = " of task " + std::to_string(task_id);
  switch (verdict) {
    case RevisionVerdict::stale:
      return Refusal(stage, RefusalCode::stale_revision,
                     "stale revision " + std::to_string(revision) + of_task + " (newest " +
                         std::to_string(newest.value_or(0)) + ")");
    case RevisionVerdict::duplicate:
      return Refusal(stage, RefusalCode::duplicate_revision,
                     "duplicate revision " + std::to_string(revision) + of_task);
    case RevisionVerdict::ended:
      return Refusal(stage, RefusalCode::task_ended,
                     "task " + std::to_string(task_id) + " already ended");
    case RevisionVerdict::first:
    case RevisionVerdict::newer:
    case RevisionVerdict::cancelled:
      break;
  }
  return std::nullopt;
}

}  // namespace datethin::runtime
