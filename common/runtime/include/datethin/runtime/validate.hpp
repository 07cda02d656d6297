#pragma once
// Input validation: every service checks what it receives before acting on it, and turns a
// problem into a Refusal (invalid_input) with a reason a person can act on. Nothing here throws on
// bad data.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "datethin/runtime/refusal.hpp"

namespace datethin::runtime {

// Physical bounds the services' input checks share, so what one stage emits the next accepts.
namespace limits {
// Nothing of this robot's scene is farther.
inline constexpr double kMaxDistanceFromBaseM = 20.0;
// Fruitlets on one bunch (real ones: hundreds).
inline constexpr double kMaxFruitletLoad = 1e5;
// FD; the strands of real bunches are under 1 m.
inline constexpr double kMaxFirstFruitletDistanceCm = 200.0;
// L that tdmp-planner plans and arm-sim runs.
inline constexpr double kMaxRemainingLengthCm = 200.0;
// | |q| - 1 | of an orientation.
inline constexpr double kUnitQuaternionTolerance = 1e-3;
// An HP6-class tool moves at a few m/s at most.
inline constexpr double kMaxToolSpeedMps = 10.0;
// tdmp-planner disposes a task's Trajectory dispose_grace_s (wall) after the task's outcome, at
// most this long; arm-sim holds a plan from before its own restart kRestartQuarantineS before it
// ends the task FAILED, so a plan whose task had already ended is disposed before then.
inline constexpr double kDefaultDisposeGraceS = 2.0;
inline constexpr double kMaxDisposeGraceS = 2.0;
inline constexpr double kRestartQuarantineS = kMaxDisposeGraceS + 1.0;
}  // namespace limits

// Collects the first problem found; checks after a failure are skipped.
class Validator {
 public:
  // `stage`: who refuses what fails here.
  explicit Validator(Stage stage = Stage::input) : stage_(stage) {}

  Validator& finite(std::string_view field, double value);
  Validator& in_range(std::string_view field, double value, double min, double max);
  Validator& positive(std::string_view field, double value);
  Validator& size_equals(std::string_view field, std::size_t actual, std::size_t expected);
  Validator& size_at_most(std::string_view field, std::size_t actual, std::size_t max);
  Validator& non_empty(std::string_view field, std::string_view value);
  Validator& check(bool ok, std::string_view reason);
  // |(w, x, y, z)| within limits::kUnitQuaternionTolerance of 1 (and finite).
  Validator& unit_quaternion(std::string_view field, double w, double x, double y, double z);
  // |(x, y, z)| at most `max`, named "FIELD distance from the base".
  Validator& distance_at_most(std::string_view field, double x, double y, double z, double max);
  // An enum's raw value below `count`; `type` with its article ("a Whorl", "an Epoch").
  Validator& known(std::string_view field, std::uint32_t raw, std::size_t count,
                   std::string_view type);

  [[nodiscard]] bool ok() const { return !refusal_; }
  // The first failure; nullopt while every check passed.
  [[nodiscard]] const std::optional<Refusal>& refusal() const { return refusal_; }

 private:
  void fail(std::string reason);
  Stage stage_;
  std::optional<Refusal> refusal_;
};

}  // namespace datethin::runtime
