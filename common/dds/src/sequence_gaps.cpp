#include "datethin/dds/sequence_gaps.hpp"

#include <algorithm>

namespace datethin::dds {

void SequenceGaps::on_sample(dds_instance_handle_t writer, std::uint64_t sequence_number) {
  if (sequence_number == 0) return;  // not stamped (a foreign writer): nothing to count
  Span& span =
      writers_.try_emplace(writer, Span{sequence_number, sequence_number, 0}).first->second;
  span.first = std::min(span.first, sequence_number);
  span.last = std::max(span.last, sequence_number);
  ++span.received;
}

std::uint64_t SequenceGaps::missing() const {
  std::uint64_t total = 0;
  for (const auto& [writer, span] : writers_) {
    const std::uint64_t expected = span.last - span.first + 1;
    // More received than the span (a writer that restarted its numbering): count nothing.
    if (expected > span.received) total += expected - span.received;
  }
  return total;
}

std::uint64_t SequenceGaps::take_new_missing() {
  const std::uint64_t now = missing();
  if (now <= reported_) return 0;
  const std::uint64_t fresh = now - reported_;
  reported_ = now;
  return fresh;
}

}  // namespace datethin::dds
