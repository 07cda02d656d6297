// What a recording says about its contract: the field list stored per topic, and the refusal of a
// recording made with another one, naming what differs.
#include "datethin/dds/contract.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

using namespace datethin;
using ::testing::HasSubstr;

namespace {
const dds::TopicTypeInfo& topic(const char* name) {
  return *dds::find_topic_type(name);
}

std::string without(const std::string& text, const std::string& item) {
  std::string out;
  std::stringstream in(text);
  for (std::string x; std::getline(in, x, ',');) {
    if (x != item) out += (out.empty() ? "" : ",") + x;
  }
  return out;
}
}  // namespace

TEST(Contract, FieldPathsNameNestedArraysAndTypes) {
  const auto paths = dds::field_paths<datethin_TaskParameters>();
  EXPECT_THAT(paths, ::testing::Contains("first_fruitlet_distance_cm:f64"));
  EXPECT_THAT(paths, ::testing::Contains("box_corners_px[4].v_px:f64"));
  EXPECT_THAT(paths, ::testing::Contains("header.producer:string<64>"));
  EXPECT_THAT(dds::field_paths<datethin_BunchTruth>(),
              ::testing::Contains("spikelets[].fruitlets[].radius_m:f64"));
}

TEST(Contract, ThisBuildsFieldListIsAccepted) {
  for (const auto& type : dds::topic_types()) {
    EXPECT_EQ(dds::contract_mismatch(type, dds::contract_text(type)), std::nullopt) << type.name;
  }
}

TEST(Contract, AFieldTheRecordingLacksIsNamed) {
  const auto& type = topic("MetaParameters");
  const auto recorded = without(dds::contract_text(type), "fixed_length_cm:f64");
  const auto why = dds::contract_mismatch(type, recorded);
  ASSERT_TRUE(why.has_value());
  EXPECT_THAT(
      *why,
      HasSubstr("MetaParameters was recorded with another contract: it lacks fixed_length_cm:f64"));
}

TEST(Contract, AFieldOnlyTheRecordingHasIsNamed) {
  const auto& type = topic("TaskCancel");
  const auto why =
      dds::contract_mismatch(type, dds::contract_text(type) + ",operator_note:string<64>");
  ASSERT_TRUE(why.has_value());
  EXPECT_THAT(*why, HasSubstr("it has operator_note:string<64> that this build has not"));
}

TEST(Contract, ARecordingWithoutFieldListsIsTheOlderContractForTaskParameters) {
  const auto why = dds::contract_mismatch(topic("TaskParameters"), std::nullopt);
  ASSERT_TRUE(why.has_value());
  EXPECT_THAT(*why,
              HasSubstr("lacks first_fruitlet_distance_cm, bundling_point_px, box_corners_px"));
}

TEST(Contract, ARecordingWithoutFieldListsIsReadForATopicThatDidNotChange) {
  EXPECT_EQ(dds::contract_mismatch(topic("TaskOutcome"), std::nullopt), std::nullopt);
}

TEST(Contract, RequireContractNamesTheFileAndEveryTopicAtFault) {
  try {
    dds::require_contract("run.db", {"TaskParameters", "TaskOutcome", "MetaParameters"},
                          [&](const std::string&) { return std::optional<std::string>(); });
    FAIL() << "accepted a recording of the older contract";
  } catch (const dds::ContractError& e) {
    EXPECT_THAT(e.what(), HasSubstr("recording run.db"));
    EXPECT_THAT(e.what(), HasSubstr("TaskParameters is of the older contract"));
    EXPECT_THAT(e.what(), HasSubstr("MetaParameters is of the older contract"));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("TaskOutcome")));
  }
}
