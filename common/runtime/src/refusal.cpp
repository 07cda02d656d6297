#include "datethin/runtime/refusal.hpp"

namespace datethin::runtime {

namespace {
// The ServiceStatus counters every stage counts these codes under.
std::string standard_counter(RefusalCode code) {
  switch (code) {
    case RefusalCode::stale_revision:
      return "stale_revisions";
    case RefusalCode::duplicate_revision:
      return "duplicate_revisions";
    default:
      return {};
  }
}
}  // namespace

Refusal::Refusal(Stage stage, RefusalCode code, std::string reason, std::string counter)
    : stage_(stage),
      code_(code),
      reason_(std::move(reason)),
      counter_(counter.empty() ? standard_counter(code) : std::move(counter)) {}

Refusal Refusal::with_reason(std::string reason) const {
  Refusal r = *this;
  r.reason_ = std::move(reason);
  return r;
}

}  // namespace datethin::runtime
