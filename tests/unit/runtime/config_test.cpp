#include "datethin/runtime/config.hpp"

#include "datethin/test_support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using datethin::runtime::Config;
using datethin::runtime::ConfigError;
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
  const datethin::test_support::TempDir temp("datethin-config-test");
  const auto path = temp / "bad.json";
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

namespace {
/// Writes `text` to a file of its own and returns the ConfigError's message of loading it.
std::string load_error_of(const std::string& name, const std::string& text) {
  const datethin::test_support::TempDir temp("datethin-config-test");
  const auto path = temp / name;
  std::ofstream(path, std::ios::binary) << text;
  std::string message;
  try {
    (void)schema().load(path.string());
  } catch (const ConfigError& e) {
    message = e.what();
  }
  std::filesystem::remove(path);
  EXPECT_NE(message.find(path.string()), std::string::npos)
      << "message does not name the file: " << message;
  return message;
}
}  // namespace

TEST(ConfigBadFiles, EmptyTruncatedAndBinaryFilesAreNotJson) {
  EXPECT_NE(load_error_of("empty.json", "").find("not valid JSON"), std::string::npos);
  EXPECT_NE(load_error_of("truncated.json", "{\"rate_hz\": 20, \"cou").find("not valid JSON"),
            std::string::npos);
  EXPECT_NE(
      load_error_of("binary.json", std::string("\x89PNG\r\n\x1a\n\0\0", 10)).find("not valid JSON"),
      std::string::npos);
  EXPECT_NE(load_error_of("bad_utf8.json", "{\"encoding\": \"\xff\xfe\"}").find("not valid JSON"),
            std::string::npos);
}

TEST(ConfigBadFiles, AConfigOfAnotherVersionNamesTheUnknownKey) {
  // A key renamed between versions: the old file names the key and lists the known ones.
  const auto m = load_error_of("old.json", R"({"frame_rate_hz": 20})");
  EXPECT_NE(m.find("unknown key 'frame_rate_hz'"), std::string::npos) << m;
  EXPECT_NE(m.find("known keys: rate_hz, count"), std::string::npos) << m;
}

TEST(ConfigBadFiles, DirectoryIsNamed) {
  const datethin::test_support::TempDir temp("datethin-config-test");
  const auto dir = temp / "dir.json";
  std::filesystem::create_directories(dir);
  try {
    (void)schema().load(dir.string());
    ADD_FAILURE() << "loaded a directory";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string() + ": is a directory"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(dir);
}

TEST(ConfigBadFiles, IntegersBeyondSixtyFourBitsAreRefused) {
  // Seen while writing fuzz/json_config: an unbounded integer key took 1e300 (and 2^64 - 1), and
  // Config::integer's cast to long long was undefined behaviour.
  ConfigSchema s;
  s.integer("seed", 1, "unbounded");
  for (const char* text :
       {R"({"seed": 1e300})", R"({"seed": 18446744073709551615})", R"({"seed": -1e19})"}) {
    try {
      (void)s.parse(text, "seed.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("seed.json: key 'seed'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("64-bit"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(s.parse(R"({"seed": 9223372036854775807})", "seed.json").integer("seed"),
            9223372036854775807LL);
  EXPECT_EQ(s.parse(R"({"seed": -4e18})", "seed.json").integer("seed"),
            -4'000'000'000'000'000'000LL);
}

TEST(ConfigBadFiles, DeeplyNestedValueGivesAShortMessage) {
  const std::string deep = "{\"count\": " + std::string(20000, '[') + std::string(20000, ']') + "}";
  const auto m = load_error_of("deep.json", deep);
  EXPECT_NE(m.find("'count' must be an integer"), std::string::npos) << m.substr(0, 200);
  EXPECT_LT(m.size(), 400u);
}

TEST(ConfigBadFiles, NumberTooLargeForADoubleIsNotValidJson) {
  // Found by fuzz/json_config (input "1e30308s"): nlohmann throws out_of_range, not parse_error,
  // for a number beyond double, and load let it escape as an uncaught exception.
  EXPECT_NE(load_error_of("overflow.json", "1e30308s").find("not valid JSON"), std::string::npos);
  EXPECT_NE(load_error_of("overflow_value.json", R"({"rate_hz": 1e400})").find("number overflow"),
            std::string::npos);
}
