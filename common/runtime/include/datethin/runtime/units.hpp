#pragma once
// Angle units for the services' configuration and geometry (degrees at the edges, radians inside).
#include <numbers>

namespace datethin::runtime {

inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

}  // namespace datethin::runtime
