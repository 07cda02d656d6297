#pragma once
// A probe that reads and writes a topic from inside a test, waiting on matched status and
// deadlines, never on a blind sleep.

#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/dds/waitset.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

namespace datethin::testkit {

template <dds::TopicType T>
class Probe {
 public:
  explicit Probe(const dds::Participant& participant)
      : participant_(participant), reader_(participant), writer_(participant) {}

  dds::Reader<T>& reader() { return reader_; }
  dds::Writer<T>& writer() { return writer_; }

  // Takes samples until `done(all_so_far)` holds or `timeout` passes; returns every valid sample.
  std::vector<dds::Owned<T>> collect(std::function<bool(const std::vector<dds::Owned<T>>&)> done,
                                     std::chrono::milliseconds timeout) {
    dds::WaitSet ws(participant_.handle());
    dds::ReadCondition rc(reader_.handle());
    ws.attach(rc.handle(), 1);
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (!done(collected_)) {
      const auto left = until - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) break;
      (void)ws.wait(std::chrono::duration_cast<std::chrono::nanoseconds>(left));
      for (auto& s : reader_.take()) {
        if (s.valid()) collected_.push_back(std::move(s.data));
      }
    }
    auto out = std::move(collected_);
    collected_.clear();  // a moved-from vector's state is unspecified
    return out;
  }

  std::vector<dds::Owned<T>> collect_n(std::size_t n, std::chrono::milliseconds timeout) {
    return collect([n](const auto& v) { return v.size() >= n; }, timeout);
  }

 private:
  const dds::Participant& participant_;
  dds::Reader<T> reader_;
  dds::Writer<T> writer_;
  std::vector<dds::Owned<T>> collected_;
};

/// The first of `samples` that is of task `task_id`, or nullptr.
template <class T>
const T* find_task(const std::vector<dds::Owned<T>>& samples, std::uint64_t task_id) {
  for (const auto& s : samples) {
    if (s->task_id == task_id) return s.get();
  }
  return nullptr;
}
/// Whether any of `samples` is of task `task_id`.
template <class T>
bool has_task(const std::vector<dds::Owned<T>>& samples, std::uint64_t task_id) {
  return find_task(samples, task_id) != nullptr;
}

/// A ServiceStatus counter's value, 0 when the status does not carry it.
inline std::uint64_t counter(const datethin_ServiceStatus& s, std::string_view name) {
  for (const auto& c : dds::view(s.counters)) {
    if (dds::get_string(c.name) == name) return c.value;
  }
  return 0;
}

}  // namespace datethin::testkit
