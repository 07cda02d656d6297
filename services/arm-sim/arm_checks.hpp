#pragma once
// What arm-sim refuses on arrival and how it reads a Trajectory, without DDS: the input rules of a
// Trajectory and a BunchTruth, the reach of any HP6 and the conversion to a motion::Trajectory.

#include "datethin.h"
#include "datethin/motion/safety.hpp"
#include "datethin/motion/trajectory.hpp"
#include "datethin/runtime/refusal.hpp"

#include <cstddef>
#include <optional>

namespace datethin::armsim {

// What any HP6 reaches about its shoulder (docs/robot.md): Trajectory goals and waypoints beyond
// it are refused. The planner plans inside a smaller, configurable shell.
[[nodiscard]] motion::Workspace hp6_reach();

// Why a Trajectory cannot be run at all (nullopt when it can): ids, enums, numbers, timing, the
// tool orientations, a service limit on its duration, and the goal and every waypoint within
// `reach`.
[[nodiscard]] std::optional<runtime::Refusal> check_trajectory(const datethin_Trajectory& t,
                                                               double max_duration_s,
                                                               const motion::Workspace& reach);

// Why a BunchTruth cannot be scored against (nullopt when it can).
[[nodiscard]] std::optional<runtime::Refusal> check_truth(const datethin_BunchTruth& t,
                                                          std::size_t max_fruitlets);

// The motion a checked Trajectory describes (tool orientations normalized).
[[nodiscard]] motion::Trajectory to_motion(const datethin_Trajectory& t);

}  // namespace datethin::armsim
