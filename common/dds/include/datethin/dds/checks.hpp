#pragma once
// Checks of incoming samples that more than one service makes, in one place so they refuse alike
// and name the field at fault. Nothing here throws on bad data; nullopt means acceptable, else the
// Refusal (Stage::input, invalid_input).

#include "datethin/dds/fields.hpp"
#include "datethin/runtime/refusal.hpp"
#include "datethin/runtime/validate.hpp"

#include "datethin.h"

#include <optional>
#include <string>
#include <string_view>

namespace datethin::dds {

// The raw value of `value` names one of E's values; `type` with its article ("a Whorl").
template <NamedEnum E>
runtime::Validator& known_enum(runtime::Validator& v, std::string_view field, const E& value,
                               std::string_view type) {
  return v.known(field, enum_raw(value), EnumNames<E>::names.size(), type);
}

// An ArmState a consumer can act on: every number finite (named by path), the tool orientation a
// unit quaternion, the tool within limits::kMaxDistanceFromBaseM of the base and slower than
// limits::kMaxToolSpeedMps, a known mode, a tracking error >= 0. Arm-specific limits (joints,
// reach) are the consumer's.
[[nodiscard]] std::optional<runtime::Refusal> check_arm_state(const datethin_ArmState& state);

// A TaskOutcome a consumer can act on: task_id set, known status, stage and kind, every number
// finite, durations and errors >= 0, fruit counts >= -1 (-1: not scored).
[[nodiscard]] std::optional<runtime::Refusal> check_task_outcome(
    const datethin_TaskOutcome& outcome);

}  // namespace datethin::dds
