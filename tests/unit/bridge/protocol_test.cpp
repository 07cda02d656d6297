// The Foxglove WebSocket protocol as bridge_protocol.hpp writes and reads it: the spec's message
// layouts, and a client's session (subscriptions, channels it publishes on) from what it sends,
// bad requests answered, never thrown.
#include "bridge_protocol.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <utility>

using namespace datethin::bridge;
using testing::ElementsAre;
using testing::HasSubstr;
using testing::IsEmpty;
using testing::SizeIs;

namespace {

class SessionTest : public testing::Test {
 protected:
  SessionTest() {
    channels_[1] = {1,       "CameraFrame", "cdr", "datethin::CameraFrame", "module datethin {};",
                    "omgidl"};
    channels_[2] = {2,       "TaskCancel", "cdr", "datethin::TaskCancel", "module datethin {};",
                    "omgidl"};
  }
  std::vector<std::string> send(const std::string& text) {
    return subscriptions_.on_text(text, channels_, publishable_).replies;
  }
  static nlohmann::json status(const std::string& text) { return nlohmann::json::parse(text); }

  std::map<std::uint32_t, Channel> channels_;
  std::set<std::string> publishable_;
  ClientSession subscriptions_;
};

TEST(Protocol, ServerInfoNamesTheServerAndItsSession) {
  const auto j = nlohmann::json::parse(server_info_json("datethin-bridge", "42", {}, {}));
  EXPECT_EQ(j["op"], "serverInfo");
  EXPECT_EQ(j["name"], "datethin-bridge");
  EXPECT_EQ(j["sessionId"], "42");
  EXPECT_THAT(j["capabilities"], IsEmpty());
  EXPECT_FALSE(j.contains("supportedEncodings"));
}

TEST(Protocol, ServerInfoListsCapabilitiesAndWhatClientsMayPublishIn) {
  const auto j =
      nlohmann::json::parse(server_info_json("b", "1", {"time", "clientPublish"}, {"cdr", "json"}));
  EXPECT_EQ(j["capabilities"], (nlohmann::json{"time", "clientPublish"}));
  EXPECT_EQ(j["supportedEncodings"], (nlohmann::json{"cdr", "json"}));
}

TEST(Protocol, TimeIsOpcodeTwoAndNanosecondsLittleEndian) {
  EXPECT_THAT(time_message(0x1122334455667788ULL),
              ElementsAre(0x02, 0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11));
}

TEST(Protocol, ClientMessageDataIsOpcodeChannelAndPayload) {
  const auto m = parse_client_message(std::string{'\x01', '\x07', '\0', '\0', '\x01', 'a', 'b'});
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->channel_id, 0x01000007U);
  EXPECT_THAT(m->payload, ElementsAre('a', 'b'));
  EXPECT_FALSE(parse_client_message(std::string{'\x01', '\x07', '\0'}).has_value());
  EXPECT_FALSE(parse_client_message(std::string{'\x02', '\x07', '\0', '\0', '\0'}).has_value());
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

TEST_F(SessionTest, SubscribeSaysWhichSubscriptionsItAdded) {
  const auto r = subscriptions_.on_text(
      R"({"op":"subscribe","subscriptions":[{"id":4,"channelId":2},{"id":5,"channelId":99}]})",
      channels_, publishable_);
  EXPECT_THAT(r.subscribed, ElementsAre(std::make_pair(4u, 2u)));
  EXPECT_THAT(r.replies, SizeIs(1));
}

TEST_F(SessionTest, AdvertisingIsNotAnOpWhenNothingIsPublishable) {
  const auto replies =
      send(R"({"op":"advertise","channels":[{"id":1,"topic":"SafetyStop","encoding":"cdr"}]})");
  ASSERT_THAT(replies, SizeIs(1));
  EXPECT_THAT(status(replies[0])["message"].get<std::string>(), HasSubstr("not supported"));
  EXPECT_EQ(subscriptions_.client_channel(1), nullptr);
}

TEST_F(SessionTest, AClientAdvertisesOnlyPublishableTopicsInCdrOrJson) {
  publishable_ = {"SafetyStop", "TaskCancel"};
  EXPECT_THAT(send(R"({"op":"advertise","channels":[{"id":1,"topic":"SafetyStop","encoding":"cdr"},
                      {"id":2,"topic":"TaskCancel","encoding":"json"}]})"),
              IsEmpty());
  ASSERT_NE(subscriptions_.client_channel(2), nullptr);
  EXPECT_EQ(subscriptions_.client_channel(2)->topic, "TaskCancel");
  EXPECT_EQ(subscriptions_.client_channel(2)->encoding, "json");
  const auto refused =
      send(R"({"op":"advertise","channels":[{"id":3,"topic":"Trajectory","encoding":"cdr"},
                 {"id":4,"topic":"SafetyStop","encoding":"ros1"}]})");
  ASSERT_THAT(refused, SizeIs(2));
  EXPECT_THAT(status(refused[0])["message"].get<std::string>(), HasSubstr("not allowed"));
  EXPECT_THAT(status(refused[1])["message"].get<std::string>(), HasSubstr("ros1"));
  EXPECT_EQ(subscriptions_.client_channel(3), nullptr);
  EXPECT_THAT(send(R"({"op":"unadvertise","channelIds":[1]})"), IsEmpty());
  EXPECT_EQ(subscriptions_.client_channel(1), nullptr);
}

TEST_F(SessionTest, SubscribeAddsEachSubscriptionOnItsChannel) {
  EXPECT_THAT(
      send(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1},{"id":5,"channelId":2}]})"),
      IsEmpty());
  EXPECT_THAT(subscriptions_.on_channel(1), ElementsAre(0u));
  EXPECT_THAT(subscriptions_.on_channel(2), ElementsAre(5u));
}

TEST_F(SessionTest, UnsubscribeRemovesItAndAnUnknownIdIsAWarning) {
  (void)send(R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":1}]})");
  EXPECT_THAT(send(R"({"op":"unsubscribe","subscriptionIds":[3]})"), IsEmpty());
  EXPECT_THAT(subscriptions_.on_channel(1), IsEmpty());
  const auto replies = send(R"({"op":"unsubscribe","subscriptionIds":[3]})");
  ASSERT_THAT(replies, SizeIs(1));
  EXPECT_EQ(status(replies[0])["level"], 1);
}

TEST_F(SessionTest, AnUnknownChannelOrAReusedIdIsAnErrorStatus) {
  (void)send(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  const auto replies = send(
      R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":99},{"id":1,"channelId":2}]})");
  ASSERT_THAT(replies, SizeIs(2));
  EXPECT_THAT(status(replies[0])["message"].get<std::string>(), HasSubstr("no channel 99"));
  EXPECT_THAT(status(replies[1])["message"].get<std::string>(), HasSubstr("in use"));
  EXPECT_EQ(subscriptions_.size(), 1u);
}

TEST_F(SessionTest, MalformedRequestsAreAnsweredNeverThrown) {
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
