#pragma once
// Samples that never arrived, counted from the writers' header sequence numbers.
//
// Cyclone DDS does not raise SAMPLE_LOST when a reliable keep-last writer or reader overwrites a
// sample its reader has not taken yet (a reader that falls behind a 60 frames/s camera): the
// sample is simply gone. Every sample we publish carries a per-writer sequence number (from 1,
// ServiceNode::stamp), so a reader can count what it missed: per writer, the span of sequence
// numbers seen minus the samples received. Late arrivals (a keyed topic taken instance by
// instance) close their gap again; missing() is exact once every sample of the span has arrived.

#include <dds/dds.h>

#include <cstdint>
#include <unordered_map>

namespace datethin::dds {

class SequenceGaps {
 public:
  void on_sample(dds_instance_handle_t writer, std::uint64_t sequence_number);
  // Samples missing across all writers: sum of (last - first + 1 - received).
  [[nodiscard]] std::uint64_t missing() const;
  // Increase of missing() since the last call, never negative (a later late arrival does not
  // un-count what was already reported). For periodic reporting.
  [[nodiscard]] std::uint64_t take_new_missing();

 private:
  struct Span {
    std::uint64_t first = 0, last = 0, received = 0;
  };
  std::unordered_map<dds_instance_handle_t, Span> writers_;
  std::uint64_t reported_ = 0;
};

}  // namespace datethin::dds
