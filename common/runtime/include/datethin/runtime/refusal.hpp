#pragma once
// Why something was refused, in one shape for the libraries and the services: the stage that
// refused, a code a program can branch on, the reason a person reads (logged, last_error, a
// TaskOutcome's reason) and the ServiceStatus counter it is counted under. Result<T> is a value or
// the Refusal of it; a check that yields no value returns std::optional<Refusal> (nullopt: passed).

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

namespace datethin::runtime {

// Who refused: the shared input checks, a pipeline stage, or a library under one.
enum class Stage : std::uint8_t {
  input,      // the shared checks of an incoming sample (Validator, dds checks)
  generator,  // bunch-generator
  fusion,     // sensor-fusion
  mapper,     // meta-mapper
  planner,    // tdmp-planner
  motion,     // the motion library: planning and its safety checks
  robot,      // the robot library: kinematics
  arm,        // arm-sim
};

enum class RefusalCode : std::uint8_t {
  invalid_input,       // a field out of its rules
  reserved_id,         // task_id 0
  stale_revision,      // older than the newest revision seen (counted: stale_revisions)
  duplicate_revision,  // the newest revision seen, again (counted: duplicate_revisions)
  task_ended,          // the task has already ended
  stale_sample,        // older than the sample in hand (frames, readings, truths, commands)
  duplicate_sample,    // the same as the sample in hand
  unreachable,         // outside what the arm reaches, or no IK solution
  unsafe_path,         // a planned path leaves the workspace or enters a keep-out volume
  plan_failed,         // no plan could be made or sent
  no_model,            // no model for the task
  model_failed,        // the model gave no usable answer
  not_found,           // perception found nothing to act on
  busy,                // a bounded queue is full
  timed_out,           // waited in vain
  restarted,           // from before this service started
};

class Refusal {
 public:
  // `counter` empty: the code's standard counter, if it has one.
  Refusal(Stage stage, RefusalCode code, std::string reason, std::string counter = {});

  [[nodiscard]] Stage stage() const { return stage_; }
  [[nodiscard]] RefusalCode code() const { return code_; }
  [[nodiscard]] const std::string& reason() const { return reason_; }
  // The ServiceStatus counter a refused input is counted under; empty: not counted.
  [[nodiscard]] const std::string& counter() const { return counter_; }

  // The same refusal told another way ("task 7: " + reason()).
  [[nodiscard]] Refusal with_reason(std::string reason) const;

  friend bool operator==(const Refusal&, const Refusal&) = default;

 private:
  Stage stage_;
  RefusalCode code_;
  std::string reason_;
  std::string counter_;
};

// Result<T>::value() of a refusal.
class RefusedAccess : public std::logic_error {
 public:
  explicit RefusedAccess(const Refusal& refusal)
      : std::logic_error("value of a refused result: " + refusal.reason()) {}
};

// A T, or the Refusal of it.
template <class T>
class [[nodiscard]] Result {
  static_assert(!std::is_same_v<std::remove_cv_t<T>, Refusal>, "a Result of a Refusal");
  static_assert(!std::is_reference_v<T> && !std::is_void_v<T>,
                "a check without a value returns std::optional<Refusal>");

 public:
  // Implicit, so a function returns either as it is.
  Result(T value) : state_(std::in_place_index<0>, std::move(value)) {}
  Result(Refusal refusal) : state_(std::in_place_index<1>, std::move(refusal)) {}

  [[nodiscard]] bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  [[nodiscard]] T& value() & {
    check();
    return std::get<0>(state_);
  }
  [[nodiscard]] const T& value() const& {
    check();
    return std::get<0>(state_);
  }
  [[nodiscard]] T&& value() && {
    check();
    return std::get<0>(std::move(state_));
  }
  // Unchecked, like std::optional's.
  [[nodiscard]] T& operator*() & { return *std::get_if<0>(&state_); }
  [[nodiscard]] const T& operator*() const& { return *std::get_if<0>(&state_); }
  [[nodiscard]] T&& operator*() && { return std::move(*std::get_if<0>(&state_)); }
  [[nodiscard]] T* operator->() { return std::get_if<0>(&state_); }
  [[nodiscard]] const T* operator->() const { return std::get_if<0>(&state_); }

  // Precondition: !ok().
  [[nodiscard]] const Refusal& refusal() const { return *std::get_if<1>(&state_); }

 private:
  void check() const {
    if (!ok()) throw RefusedAccess(refusal());
  }
  std::variant<T, Refusal> state_;
};

}  // namespace datethin::runtime
