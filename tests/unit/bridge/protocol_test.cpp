// The Foxglove WebSocket protocol as bridge_protocol.hpp writes and reads it: the spec's message
// layouts, and a client's subscriptions from what it sends, bad requests answered, never thrown.
#include "bridge_protocol.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace datethin::bridge;
using testing::ElementsAre;
using testing::HasSubstr;
using testing::IsEmpty;
using testing::SizeIs;

namespace {

class SubscriptionsTest : public testing::Test {
 protected:
  SubscriptionsTest() {
    channels_[1] = {1,       "CameraFrame", "cdr", "datethin::CameraFrame", "module datethin {};",
                    "omgidl"};
    channels_[2] = {2,       "TaskCancel", "cdr", "datethin::TaskCancel", "module datethin {};",
                    "omgidl"};
  }
  std::vector<std::string> send(const std::string& text) {
    return subscriptions_.on_text(text, channels_);
  }
  static nlohmann::json status(const std::string& text) { return nlohmann::json::parse(text); }

  std::map<std::uint32_t, Channel> channels_;
  Subscriptions subscriptions_;
};

TEST(Protocol, ServerInfoNamesTheServerAndItsSession) {
  const auto j = nlohmann::json::parse(server_info_json("datethin-bridge", "42"));
  EXPECT_EQ(j["op"], "serverInfo");
  EXPECT_EQ(j["name"], "datethin-bridge");
  EXPECT_EQ(j["sessionId"], "42");
  EXPECT_TRUE(j["capabilities"].is_array());
}

TEST(Protocol, AdvertiseListsEachChannelWithItsSchemaAndEncodings) {
  const auto j = nlohmann::json::parse(
      advertise_json({{7, "TaskCancel", "cdr", "datethin::TaskCancel", "idl text", "omgidl"}}));
  EXPECT_EQ(j["op"], "advertise");
  ASSERT_THAT(j["channels"], SizeIs(1));
  const auto& c = j["channels"][0];
  EXPECT_EQ(c["id"], 7);
  EXPECT_EQ(c["topic"], "TaskCancel");
  EXPECT_EQ(c["encoding"], "cdr");
  EXPECT_EQ(c["schemaName"], "datethin::TaskCancel");
  EXPECT_EQ(c["schema"], "idl text");
  EXPECT_EQ(c["schemaEncoding"], "omgidl");
}

TEST(Protocol, MessageDataIsOpcodeSubscriptionTimeAndPayloadLittleEndian) {
  const std::uint8_t payload[] = {0xAA, 0xBB};
  const auto bytes = message_data(0x01020304U, 0x1122334455667788ULL, payload, sizeof payload);
  EXPECT_THAT(bytes, ElementsAre(0x01, 0x04, 0x03, 0x02, 0x01, 0x88, 0x77, 0x66, 0x55, 0x44, 0x33,
                                 0x22, 0x11, 0xAA, 0xBB));
}

TEST_F(SubscriptionsTest, SubscribeAddsEachSubscriptionOnItsChannel) {
  EXPECT_THAT(
      send(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1},{"id":5,"channelId":2}]})"),
      IsEmpty());
  EXPECT_THAT(subscriptions_.on_channel(1), ElementsAre(0u));
  EXPECT_THAT(subscriptions_.on_channel(2), ElementsAre(5u));
}

TEST_F(SubscriptionsTest, UnsubscribeRemovesItAndAnUnknownIdIsAWarning) {
  (void)send(R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":1}]})");
  EXPECT_THAT(send(R"({"op":"unsubscribe","subscriptionIds":[3]})"), IsEmpty());
  EXPECT_THAT(subscriptions_.on_channel(1), IsEmpty());
  const auto replies = send(R"({"op":"unsubscribe","subscriptionIds":[3]})");
  ASSERT_THAT(replies, SizeIs(1));
  EXPECT_EQ(status(replies[0])["level"], 1);
}

TEST_F(SubscriptionsTest, AnUnknownChannelOrAReusedIdIsAnErrorStatus) {
  (void)send(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  const auto replies = send(
      R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":99},{"id":1,"channelId":2}]})");
  ASSERT_THAT(replies, SizeIs(2));
  EXPECT_THAT(status(replies[0])["message"].get<std::string>(), HasSubstr("no channel 99"));
  EXPECT_THAT(status(replies[1])["message"].get<std::string>(), HasSubstr("in use"));
  EXPECT_EQ(subscriptions_.size(), 1u);
}

TEST_F(SubscriptionsTest, MalformedRequestsAreAnsweredNeverThrown) {
  for (const char* text :
       {"", "not json", "[1,2]", R"({"op":3})", R"({"op":"subscribe","subscriptions":7})",
        R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
        R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})",
        R"({"op":"getParameters","parameterNames":[]})"}) {
    const auto replies = send(text);
    ASSERT_THAT(replies, SizeIs(1)) << text;
    EXPECT_EQ(status(replies[0])["level"], 2) << text;
  }
  EXPECT_EQ(subscriptions_.size(), 0u);
}

}  // namespace
