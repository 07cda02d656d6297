#pragma once
// The arm's tool paths as a foxglove.SceneUpdate (JSON encoding): the planned path with its goal
// and the path the tool took, so Foxglove's 3D panel shows plan against execution.

#include "datethin/foxglove/images.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace datethin::foxglove {

[[nodiscard]] Schema scene_update_schema();

struct Point3 {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
};

struct ToolPaths {
  std::int64_t time_ns = 0;
  std::string frame_id;  // the arm's base frame
  std::uint64_t task_id = 0;
  std::vector<Point3> planned;   // the Trajectory's waypoints
  std::vector<Point3> executed;  // the tool positions ArmState reported for that task
  std::optional<Point3> goal;
};

// Two entities: "planned" (a line strip and the goal as a sphere) and "executed" (a line strip),
// each carrying the task id as metadata.
[[nodiscard]] nlohmann::json tool_paths_message(const ToolPaths& paths);

}  // namespace datethin::foxglove
