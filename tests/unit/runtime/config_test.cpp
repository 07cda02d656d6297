#include "datethin/runtime/config.hpp"

#include "datethin/test_support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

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

TEST(ConfigSchema, TheDescribedDefaultsLoadBack) {
  const auto c = schema().parse(schema().describe(), "printed");
  EXPECT_EQ(c.integer("count"), 200);
  EXPECT_EQ(c.string("encoding"), "bgr8");
  EXPECT_EQ(c.string_list("topics").size(), 1u);
}

TEST(ConfigSchema, CommentsAreAllowedAndBadJsonIsStillNamed) {
  EXPECT_EQ(schema().parse("{ /* a note */ \"count\": 7 // bunches\n}", "t").integer("count"), 7);
  try {
    (void)schema().parse("{\"count\": 7,}", "t.json");
    FAIL() << "a trailing comma is not JSON";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("t.json: not valid JSON"));
  }
}

TEST(ConfigSchema, UnknownKeyIsNamed) {
  const auto m = message_of({{"rate_hzz", 3}});
  EXPECT_THAT(m, testing::HasSubstr("unknown key 'rate_hzz'"));
  EXPECT_THAT(m, testing::HasSubstr("test.json"));
}

TEST(ConfigSchema, WrongTypeIsNamed) {
  const auto m = message_of({{"sway", "yes"}});
  EXPECT_THAT(m, testing::HasSubstr("'sway' must be true or false"));
  EXPECT_THAT(message_of({{"count", 2.5}}), testing::HasSubstr("'count' must be an integer"));
}

TEST(ConfigSchema, OutOfRangeIsNamed) {
  const auto m = message_of({{"rate_hz", 5000}});
  EXPECT_THAT(m, testing::HasSubstr("'rate_hz'"));
  EXPECT_THAT(m, testing::HasSubstr("outside its range"));
  EXPECT_THAT(m, testing::HasSubstr("[0.1, 1000]")) << "bounds as written, not 0.100000";
  EXPECT_THAT(schema().describe(), testing::HasSubstr("bunches [0, 1000000]"));
}

TEST(ConfigSchema, ChoiceIsEnforced) {
  EXPECT_THAT(message_of({{"encoding", "tiff"}}), testing::HasSubstr("not one of: bgr8, png"));
}

TEST(ConfigSchema, TopLevelMustBeObject) {
  EXPECT_THAT(message_of(nlohmann::json::array()), testing::HasSubstr("JSON object"));
}

TEST(ConfigSchema, LoadReportsBadJsonWithFileName) {
  const datethin::test_support::TempDir temp("datethin-config-test");
  const auto path = temp / "bad.json";
  std::ofstream(path) << "{ \"count\": ";
  try {
    (void)schema().load(path.string());
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), testing::HasSubstr(path.string()));
    EXPECT_THAT(std::string(e.what()), testing::HasSubstr("not valid JSON"));
  }
  std::filesystem::remove(path);
}

TEST(ConfigSchema, DescribeListsEveryKey) {
  const auto s = schema();
  const auto text = s.describe();
  for (const auto& k : s.keys()) EXPECT_THAT(text, testing::HasSubstr("\"" + k.name + "\""));
}

TEST(ConfigSchema, ReadNumbersFillsEachMemberFromItsKey) {
  struct Rates {
    double rate_hz = 0.0;
    double again_hz = 0.0;
  } r;
  const auto c = schema().validate(nlohmann::json{{"rate_hz", 2.5}}, "t");
  c.read_numbers({{"rate_hz", r.rate_hz}, {"rate_hz", r.again_hz}});
  EXPECT_DOUBLE_EQ(r.rate_hz, 2.5);
  EXPECT_DOUBLE_EQ(r.again_hz, 2.5);
}

TEST(ConfigSchema, ReadNumbersNamesAKeyOutsideTheSchema) {
  double value = 0.0;
  const auto c = schema().validate(nlohmann::json::object(), "t");
  try {
    c.read_numbers({{"rate_hzz", value}});
    FAIL() << "read_numbers accepted a key outside the schema";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("rate_hzz"));
  }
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
  EXPECT_THAT(error("rate_hz=1000"), testing::HasSubstr("rate_hz")) << "out of range";
  EXPECT_THAT(error("speed=1"), testing::HasSubstr("unknown key 'speed'"));
  EXPECT_THAT(error("rate_hz"), testing::HasSubstr("KEY=VALUE"));
  EXPECT_THAT(error("rate_hz=fast"), testing::HasSubstr("not a value"));
  EXPECT_THAT(error("sway=1"), testing::HasSubstr("sway")) << "a number is not a boolean";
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
  EXPECT_THAT(message, testing::HasSubstr(path.string()))
      << "message does not name the file: " << message;
  return message;
}
}  // namespace

TEST(ConfigBadFiles, EmptyTruncatedAndBinaryFilesAreNotJson) {
  EXPECT_THAT(load_error_of("empty.json", ""), testing::HasSubstr("not valid JSON"));
  EXPECT_THAT(load_error_of("truncated.json", "{\"rate_hz\": 20, \"cou"),
              testing::HasSubstr("not valid JSON"));
  EXPECT_THAT(load_error_of("binary.json", std::string("\x89PNG\r\n\x1a\n\0\0", 10)),
              testing::HasSubstr("not valid JSON"));
  EXPECT_THAT(load_error_of("bad_utf8.json", "{\"encoding\": \"\xff\xfe\"}"),
              testing::HasSubstr("not valid JSON"));
}

TEST(ConfigBadFiles, AConfigOfAnotherVersionNamesTheUnknownKey) {
  // A key renamed between versions: the old file names the key and lists the known ones.
  const auto m = load_error_of("old.json", R"({"frame_rate_hz": 20})");
  EXPECT_THAT(m, testing::HasSubstr("unknown key 'frame_rate_hz'"));
  EXPECT_THAT(m, testing::HasSubstr("known keys: rate_hz, count")) << m;
}

TEST(ConfigBadFiles, DirectoryIsNamed) {
  const datethin::test_support::TempDir temp("datethin-config-test");
  const auto dir = temp / "dir.json";
  std::filesystem::create_directories(dir);
  try {
    (void)schema().load(dir.string());
    ADD_FAILURE() << "loaded a directory";
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), testing::HasSubstr(dir.string() + ": is a directory"))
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
      EXPECT_THAT(std::string(e.what()), testing::HasSubstr("seed.json: key 'seed'")) << e.what();
      EXPECT_THAT(std::string(e.what()), testing::HasSubstr("64-bit")) << e.what();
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
  EXPECT_THAT(m, testing::HasSubstr("'count' must be an integer")) << m.substr(0, 200);
  EXPECT_LT(m.size(), 400u);
}

TEST(ConfigBadFiles, NumberTooLargeForADoubleIsNotValidJson) {
  // Found by fuzz/json_config (input "1e30308s"): nlohmann throws out_of_range, not parse_error,
  // for a number beyond double, and load let it escape as an uncaught exception.
  EXPECT_THAT(load_error_of("overflow.json", "1e30308s"), testing::HasSubstr("not valid JSON"));
  EXPECT_THAT(load_error_of("overflow_value.json", R"({"rate_hz": 1e400})"),
              testing::HasSubstr("number overflow"));
}
