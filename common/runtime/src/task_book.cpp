#include "datethin/runtime/task_book.hpp"

namespace datethin::runtime {

std::optional<CountedRejection> revision_rejection(RevisionVerdict verdict, std::uint64_t task_id,
                                                   std::uint32_t revision,
                                                   std::optional<std::uint32_t> newest) {
  const std::string of_task = " of task " + std::to_string(task_id);
  switch (verdict) {
    case RevisionVerdict::stale:
      return CountedRejection{"stale revision " + std::to_string(revision) + of_task + " (newest " +
                                  std::to_string(newest.value_or(0)) + ")",
                              "stale_revisions"};
    case RevisionVerdict::duplicate:
      return CountedRejection{"duplicate revision " + std::to_string(revision) + of_task,
                              "duplicate_revisions"};
    case RevisionVerdict::ended:
      return CountedRejection{"task " + std::to_string(task_id) + " already ended", {}};
    case RevisionVerdict::first:
    case RevisionVerdict::newer:
    case RevisionVerdict::cancelled:
      break;
  }
  return std::nullopt;
}

}  // namespace datethin::runtime
