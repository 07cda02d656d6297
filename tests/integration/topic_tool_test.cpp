// The topic tool against a probe: pub reaches a reader, echo prints what a writer sends.
#include "datethin/dds/json.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

TEST(TopicTool, PubDeliversTheGivenSample) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_TaskCancel> probe(participant);
  Process pub(bin_path("datethin-topic"),
              {"pub", "TaskCancel", R"({"task_id": 42, "reason": "hold that bunch"})", "--count",
               "3", "--rate", "50", "--wait-matched", "1"},
              domain.id());
  // Keep-last 1 per task: the reader may see only the newest of the three; it must see that one.
  const auto got = probe.collect(
      [](const auto& v) { return !v.empty() && v.back()->header.sequence_number == 3; }, 15s);
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back()->task_id, 42u);
  EXPECT_EQ(dds::get_string(got.back()->reason), "hold that bunch");
  EXPECT_EQ(dds::get_string(got.back()->header.producer), "datethin-topic");
  EXPECT_EQ(got.back()->header.sequence_number, 3u);
  const auto st = pub.wait_for_exit(15s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
}

TEST(TopicTool, PubAndEchoCarryTheFirstFruitletAndTheBoxInPixels) {
  DomainLease domain;
  Process echo(bin_path("datethin-topic"),
               {"echo", "TaskParameters", "--count", "1", "--timeout", "20"}, domain.id());
  const std::string sample = R"({"task_id": 5, "first_fruitlet_distance_cm": 9.5,
      "bundling_point_px": {"u_px": 320.5, "v_px": 101.0},
      "box_corners_px": [{"u_px": 300.0, "v_px": 100.0}, {"u_px": 340.0, "v_px": 100.0},
                         {"u_px": 340.0, "v_px": 400.0}, {"u_px": 300.0, "v_px": 400.0}]})";
  Process pub(bin_path("datethin-topic"), {"pub", "TaskParameters", sample, "--wait-matched", "1"},
              domain.id());
  const auto st = echo.wait_for_exit(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0) << echo.stderr_text();
  std::stringstream lines(echo.stdout_text());
  std::string line;
  ASSERT_TRUE(std::getline(lines, line)) << pub.stderr_text();
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["first_fruitlet_distance_cm"], 9.5);
  EXPECT_EQ(j["bundling_point_px"], nlohmann::json::parse(sample)["bundling_point_px"]);
  EXPECT_EQ(j["box_corners_px"], nlohmann::json::parse(sample)["box_corners_px"]);
}

TEST(TopicTool, PubRefusesABadFieldAndNamesIt) {
  DomainLease domain;
  std::string err;
  const auto st =
      run_to_end(bin_path("datethin-topic"), {"pub", "SonarReading", R"({"range": 1.0})"},
                 domain.id(), 10s, nullptr, &err);
  EXPECT_EQ(st.code, 2);
  EXPECT_THAT(err, testing::HasSubstr("'range': unknown field"));
  const auto unknown = run_to_end(bin_path("datethin-topic"), {"pub", "NoSuchTopic", "{}"},
                                  domain.id(), 10s, nullptr, &err);
  EXPECT_EQ(unknown.code, 2);
  EXPECT_THAT(err, testing::HasSubstr("unknown topic 'NoSuchTopic'"));
}

TEST(TopicTool, EchoPrintsJsonLinesAndExitsAfterCount) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  dds::Writer<datethin_SafetyStop> writer(participant);
  Process echo(bin_path("datethin-topic"),
               {"echo", "SafetyStop", "--count", "1", "--timeout", "20"}, domain.id());
  ASSERT_TRUE(writer.wait_for_matched(1, 15s));
  dds::Owned<datethin_SafetyStop> stop;
  dds::set_string(stop->source, "operator");
  stop->command = datethin_SAFETY_HOLD;
  dds::set_string(stop->reason, "person under the palm");
  writer.write(*stop);
  const auto st = echo.wait_for_exit(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
  std::stringstream lines(echo.stdout_text());
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["command"], "SAFETY_HOLD");
  EXPECT_EQ(j["reason"], "person under the palm");
}

TEST(TopicTool, EchoTimesOutWithExitCodeThree) {
  DomainLease domain;
  const auto st =
      run_to_end(bin_path("datethin-topic"),
                 {"echo", "ArmState", "--count", "1", "--timeout", "0.5"}, domain.id(), 10s);
  EXPECT_EQ(st.code, 3);
}
