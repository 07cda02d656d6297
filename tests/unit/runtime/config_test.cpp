#include "datethin/runtime/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using datethin::runtime::ConfigError;
using datethin::runtime::Config;
using datethin::runtime::ConfigSchema;

namespace {
ConfigSchema schema() {
  ConfigSchema s;
  s.number("rate_hz", 10.0, "frames per second", 0.1, 1000.0)
      .integer("count", 200, "bunches", 0, 1e6)
      .boolean("sway", false, "move bunches")
      .string("encoding", "bgr8", "image encoding", {"bgr8", "png"})
      .string_list("topics", {"CameraFrame"}, "topics");
  return s;
}

std::string message_of(const nlohmann::json& j) {
  try {
    (void)schema().validate(j, "test.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ConfigSchema, DefaultsFillAbsentKeys) {
  const auto c = schema().validate(nlohmann::json{{"count", 5}}, "t");
  EXPECT_EQ(c.integer("count"), 5);
  EXPECT_DOUBLE_EQ(c.number("rate_hz"), 10.0);
  EXPECT_FALSE(c.boolean("sway"));
  EXPECT_EQ(c.string("encoding"), "bgr8");
  EXPECT_EQ(c.string_list("topics").size(), 1u);
}

TEST(ConfigSchema, UnknownKeyIsNamed) {
  const auto m = message_of({{"rate_hzz", 3}});
  EXPECT_NE(m.find("unknown key 'rate_hzz'"), std::string::npos) << m;
  EXPECT_NE(m.find("test.json"), std::string::npos) << m;
}

TEST(ConfigSchema, WrongTypeIsNamed) {
  const auto m = message_of({{"sway", "yes"}});
  EXPECT_NE(m.find("'sway' must be true or false"), std::string::npos) << m;
  EXPECT_NE(message_of({{"count", 2.5}}).find("'count' must be an integer"), std::string::npos);
}

TEST(ConfigSchema, OutOfRangeIsNamed) {
  const auto m = message_of({{"rate_hz", 5000}});
  EXPECT_NE(m.find("'rate_hz'"), std::string::npos) << m;
  EXPECT_NE(m.find("outside its range"), std::string::npos) << m;
}

TEST(ConfigSchema, ChoiceIsEnforced) {
  EXPECT_NE(message_of({{"encoding", "tiff"}}).find("not one of: bgr8, png"), std::string::npos);
}

TEST(ConfigSchema, TopLevelMustBeObject) {
  EXPECT_NE(message_of(nlohmann::json::array()).find("JSON object"), std::string::npos);
}

TEST(ConfigSchema, LoadReportsBadJsonWithFileName) {
  const auto path = std::filesystem::temp_directory_path() / "datethin_config_test_bad.json";
  std::ofstream(path) << "{ \"count\": ";
  try {
    (void)schema().load(path.string());
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos);
  }
  std::filesystem::remove(path);
}

TEST(ConfigSchema, DescribeListsEveryKey) {
  const auto s = schema();
  const auto text = s.describe();
  for (const auto& k : s.keys()) EXPECT_NE(text.find("\"" + k.name + "\""), std::string::npos);
}

TEST(ConfigOverrides, SetKeysOverTheFileAndValidatesThem) {
  ConfigSchema schema;
  schema.number("rate_hz", 10.0, "rate", 0.1, 100.0)
      .string("arm_id", "", "arm")
      .boolean("sway", false, "sway")
      .string_list("topics", {"a"}, "topics");
  const Config c = schema.load("", {"rate_hz=20", "arm_id=arm-2", "sway=true", "topics=x,y"});
  EXPECT_DOUBLE_EQ(c.number("rate_hz"), 20.0);
  EXPECT_EQ(c.string("arm_id"), "arm-2");
  EXPECT_TRUE(c.boolean("sway"));
  EXPECT_EQ(c.string_list("topics"), (std::vector<std::string>{"x", "y"}));
  const auto error = [&](const std::string& o) {
    try {
      (void)schema.load("", {o});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("rate_hz=1000").find("rate_hz"), std::string::npos) << "out of range";
  EXPECT_NE(error("speed=1").find("unknown key 'speed'"), std::string::npos);
  EXPECT_NE(error("rate_hz").find("KEY=VALUE"), std::string::npos);
  EXPECT_NE(error("rate_hz=fast").find("not a value"), std::string::npos);
  EXPECT_NE(error("sway=1").find("sway"), std::string::npos) << "a number is not a boolean";
}
