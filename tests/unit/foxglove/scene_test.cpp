#include "datethin/foxglove/scene.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace fg = datethin::foxglove;
using nlohmann::json;

namespace {
fg::ToolPaths paths() {
  return {.time_ns = 1'500'000'000,
          .frame_id = "base",
          .task_id = 42,
          .planned = {{0, 0, 1}, {0.5, 0, 1}, {1, 0, 1}},
          .executed = {{0, 0, 1}, {0.2, 0, 1}},
          .goal = fg::Point3{1, 0, 1}};
}
}  // namespace

TEST(ToolPaths, ThePlanWithItsGoalAndTheExecutionAreTwoEntities) {
  const json m = fg::tool_paths_message(paths());
  ASSERT_EQ(m["entities"].size(), 2u);
  const json& planned = m["entities"][0];
  EXPECT_EQ(planned["id"], "planned");
  EXPECT_EQ(planned["frame_id"], "base");
  EXPECT_EQ(planned["timestamp"], (json{{"sec", 1}, {"nsec", 500'000'000}}));
  EXPECT_EQ(planned["lines"][0]["points"].size(), 3u);
  EXPECT_EQ(planned["spheres"][0]["pose"]["position"], (json{{"x", 1.0}, {"y", 0.0}, {"z", 1.0}}));
  EXPECT_EQ(planned["metadata"][0], (json{{"key", "task_id"}, {"value", "42"}}));
  const json& executed = m["entities"][1];
  EXPECT_EQ(executed["id"], "executed");
  EXPECT_EQ(executed["lines"][0]["points"][1], (json{{"x", 0.2}, {"y", 0.0}, {"z", 1.0}}));
  EXPECT_TRUE(executed["spheres"].empty());
}

TEST(ToolPaths, NoGoalNoSphere) {
  fg::ToolPaths p = paths();
  p.goal.reset();
  EXPECT_TRUE(fg::tool_paths_message(p)["entities"][0]["spheres"].empty());
}

TEST(ToolPaths, TheSchemaIsFoxglovesSceneUpdateAsJsonSchema) {
  const fg::Schema s = fg::scene_update_schema();
  EXPECT_EQ(s.name, "foxglove.SceneUpdate");
  EXPECT_EQ(s.encoding, "jsonschema");
  const json schema = json::parse(s.text);
  EXPECT_TRUE(schema["properties"].contains("entities"));
  EXPECT_TRUE(schema["properties"].contains("deletions"));
}
