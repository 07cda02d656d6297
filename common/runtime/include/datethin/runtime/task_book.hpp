#pragma once
// The task lifecycle every stage keeps (docs/architecture.md, "The task lifecycle"): the newest
// revision seen of each open task, the tasks that ended (their outcome was seen or they were
// cancelled) and the tasks cancelled before any of their samples arrived. A sample is judged
// first, newer, stale, a duplicate, of an ended task or of a task cancelled early; what a stage
// does with each verdict is its own policy. Every memory is bounded: beyond `capacity` ids the
// oldest are forgotten (a sample of a forgotten task counts as first), so a flood of ids never
// grows it.

#include <cstddef>
#include <cstdint>
#include <list>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <variant>
#include <vector>

#include "datethin/runtime/refusal.hpp"

namespace datethin::runtime {

// task_id 0 names no task: ArmState reports it while the arm is idle.
inline constexpr std::uint64_t kIdleTaskId = 0;
inline constexpr std::string_view kReservedTaskIdReason =
    "task_id 0 is reserved (ArmState uses it for idle)";
[[nodiscard]] constexpr bool is_reserved_task_id(std::uint64_t task_id) {
  return task_id == kIdleTaskId;
}
// `stage`'s refusal of task_id 0 (kReservedTaskIdReason).
[[nodiscard]] Refusal reserved_task_id_refusal(Stage stage);

// Ids a stage remembers unless configured otherwise.
inline constexpr std::size_t kDefaultTaskMemory = 4096;

enum class RevisionVerdict {
  first,      // the task's first sample
  newer,      // a later revision of an open task
  stale,      // older than the newest seen
  duplicate,  // the newest seen, again (re-delivery, replay)
  ended,      // the task has ended: nothing more is done for it
  cancelled,  // cancelled before its first sample: the stage ends it as cancelled
};

[[nodiscard]] constexpr bool accepted(RevisionVerdict v) {
  return v == RevisionVerdict::first || v == RevisionVerdict::newer;
}

// `stage`'s refusal of a stale, duplicate or ended revision, worded alike by every stage:
// "stale revision 2 of task 7 (newest 3)", "duplicate revision 3 of task 7",
// "task 7 already ended"; counted as stale_revisions / duplicate_revisions. nullopt for the other
// verdicts, which are the stage's to answer.
[[nodiscard]] std::optional<Refusal> revision_refusal(Stage stage, RevisionVerdict verdict,
                                                      std::uint64_t task_id, std::uint32_t revision,
                                                      std::optional<std::uint32_t> newest);

// `Order` is what orders a task's samples (a revision number; sensor-fusion uses capture time),
// `Payload` what the stage keeps of an open task, kept in the order the tasks opened.
template <class Order = std::uint32_t, class Payload = std::monostate>
class TaskBook {
 public:
  struct OpenTask {
    std::uint64_t task_id = 0;
    Order newest{};
    Payload payload{};
  };

  explicit TaskBook(std::size_t capacity = kDefaultTaskMemory)
      : capacity_(capacity < 1 ? 1 : capacity) {}

  // The verdict on a sample, without recording it.
  [[nodiscard]] RevisionVerdict verdict(std::uint64_t task_id, Order order) const {
    if (cancelled_early_.contains(task_id)) return RevisionVerdict::cancelled;
    if (ended_.contains(task_id)) return RevisionVerdict::ended;
    const auto it = index_.find(task_id);
    if (it == index_.end()) return RevisionVerdict::first;
    const Order& newest = it->second->newest;
    if (order > newest) return RevisionVerdict::newer;
    return order == newest ? RevisionVerdict::duplicate : RevisionVerdict::stale;
  }

  // The verdict, recording the sample as the task's newest when it is new or newer.
  RevisionVerdict offer(std::uint64_t task_id, Order order) {
    const RevisionVerdict v = verdict(task_id, order);
    if (accepted(v)) record(task_id, order);
    return v;
  }

  // Opens the task (last in the open order) or moves its newest to `order`, keeping its place and
  // payload. Returns the payload.
  Payload& record(std::uint64_t task_id, Order order) {
    if (const auto it = index_.find(task_id); it != index_.end()) {
      it->second->newest = order;
      return it->second->payload;
    }
    open_.push_back({task_id, order, Payload{}});
    index_.emplace(task_id, std::prev(open_.end()));
    while (open_.size() > capacity_) {
      index_.erase(open_.front().task_id);
      open_.pop_front();
    }
    return open_.back().payload;
  }

  [[nodiscard]] const OpenTask* find(std::uint64_t task_id) const {
    const auto it = index_.find(task_id);
    return it == index_.end() ? nullptr : &*it->second;
  }
  [[nodiscard]] Payload* payload(std::uint64_t task_id) {
    const auto it = index_.find(task_id);
    return it == index_.end() ? nullptr : &it->second->payload;
  }
  [[nodiscard]] const Payload* payload(std::uint64_t task_id) const {
    const auto it = index_.find(task_id);
    return it == index_.end() ? nullptr : &it->second->payload;
  }
  [[nodiscard]] std::optional<Order> newest(std::uint64_t task_id) const {
    const OpenTask* open = find(task_id);
    return open ? std::optional<Order>(open->newest) : std::nullopt;
  }
  [[nodiscard]] bool is_open(std::uint64_t task_id) const { return index_.contains(task_id); }
  [[nodiscard]] bool ended(std::uint64_t task_id) const { return ended_.contains(task_id); }

  // The task is over (outcome seen, refused, cancelled): it leaves the open tasks and later samples
  // are judged ended.
  void end(std::uint64_t task_id) {
    forget(task_id);
    cancelled_early_.erase(task_id);
    remember(ended_, ended_order_, task_id);
  }

  // Drops an open task without remembering it: a stage that starts a task over when it comes back
  // (sensor-fusion keeps its own, timed memory of ended tasks).
  void forget(std::uint64_t task_id) {
    if (const auto it = index_.find(task_id); it != index_.end()) {
      open_.erase(it->second);
      index_.erase(it);
    }
  }

  // TaskCancel. True when the task is open: the caller ends it. Otherwise, unless it already ended,
  // the cancel is remembered and the task's first sample is judged `cancelled`.
  bool cancel(std::uint64_t task_id) {
    if (is_open(task_id)) return true;
    if (!ended(task_id)) remember(cancelled_early_, cancelled_early_order_, task_id);
    return false;
  }

  // Open tasks in the order they opened.
  [[nodiscard]] const std::list<OpenTask>& open_tasks() const { return open_; }
  [[nodiscard]] std::vector<std::uint64_t> open_ids() const {
    std::vector<std::uint64_t> ids;
    ids.reserve(open_.size());
    for (const OpenTask& t : open_) ids.push_back(t.task_id);
    return ids;
  }
  [[nodiscard]] std::size_t open_count() const { return open_.size(); }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }

 private:
  void remember(std::unordered_set<std::uint64_t>& ids, std::list<std::uint64_t>& order,
                std::uint64_t task_id) {
    if (!ids.insert(task_id).second) return;
    order.push_back(task_id);
    while (order.size() > capacity_) {
      ids.erase(order.front());
      order.pop_front();
    }
  }

  std::size_t capacity_;
  std::list<OpenTask> open_;
  using OpenIterator = typename std::list<OpenTask>::iterator;
  std::unordered_map<std::uint64_t, OpenIterator> index_;
  std::unordered_set<std::uint64_t> ended_;
  std::list<std::uint64_t> ended_order_;
  std::unordered_set<std::uint64_t> cancelled_early_;
  std::list<std::uint64_t> cancelled_early_order_;
};

}  // namespace datethin::runtime
