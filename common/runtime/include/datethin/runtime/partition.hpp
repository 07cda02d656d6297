#pragma once
// Scale-out by task id (docs/services.md, "Scale-out"): N instances of a stage each own one
// partition of the task ids and handle only those; the task topics are transient-local, so a
// restarted instance with the same partition receives its tasks still in flight.

#include <cstdint>
#include <string>

namespace datethin::runtime {

struct Partition {
  std::uint32_t index = 1;  // 1-based: partition `index` of `count`
  std::uint32_t count = 1;

  // "K/N" with 1 <= K <= N <= 1024; throws std::invalid_argument with the reason otherwise.
  static Partition parse(const std::string& text);
  // Whether this partition handles `task_id`. The id is mixed first (splitmix64), so ids that
  // share low bits (live-feed ids: camera hash and frame sequence) still spread evenly.
  [[nodiscard]] bool owns(std::uint64_t task_id) const;
  [[nodiscard]] bool all() const { return count == 1; }
  [[nodiscard]] std::string to_string() const;
};

}  // namespace datethin::runtime
