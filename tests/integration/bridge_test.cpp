// datethin-bridge against Foxglove's own WebSocket client (@foxglove/ws-protocol in Node,
// tests/node/bridge_client.mjs): serverInfo, every contract topic advertised as CDR with its IDL
// schema, samples published on DDS decoded by the client with that schema, and nothing more once
// it unsubscribed.
#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/dds/sample.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <future>
#include <string>
#include <thread>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {

class BridgeClient : public testing::Test {
 protected:
  BridgeClient()
      : port_(18000 + domain_.id()),
        bridge_(bin_path("datethin-bridge"), {"--port", std::to_string(port_)}, domain_.id()),
        participant_(domain_.id()),
        writer_(participant_) {}

  // bridge_client.mjs subscribed to TaskCancel until `count` messages, while TaskCancel samples
  // with task ids 1, 2, ... are published every 50 ms; its report.
  nlohmann::json client_report(int count) {
    const auto node = find_on_path("node");
    if (!node) {
      ADD_FAILURE() << "no node on PATH: the bridge tests need Node 20";
      return {};
    }
    std::atomic<bool> done{false};
    auto client = std::async(std::launch::async, [&] {
      std::string out, err;
      const ExitStatus st = run_to_end(
          *node,
          {source_path("tests/node/bridge_client.mjs"), "ws://127.0.0.1:" + std::to_string(port_),
           "TaskCancel", std::to_string(count), "30000"},
          std::nullopt, 40s, &out, &err);
      done = true;
      return std::make_pair(st, out + "\n" + err);
    });
    dds::Owned<datethin_TaskCancel> cancel;
    for (std::uint64_t id = 1; !done && id < 2000; ++id) {
      cancel->task_id = id;
      cancel->header.sequence_number = id;
      writer_.write(*cancel);
      std::this_thread::sleep_for(50ms);
    }
    const auto [st, text] = client.get();
    if (!st.exited || st.code != 0) {
      ADD_FAILURE() << "bridge_client.mjs exited " << st.code << ": " << text
                    << "\nbridge: " << bridge_.stderr_text();
      return {};
    }
    return nlohmann::json::parse(text.substr(0, text.find('\n')));
  }

  DomainLease domain_;
  int port_;
  Process bridge_;
  dds::Participant participant_;
  dds::Writer<datethin_TaskCancel> writer_;
};

TEST_F(BridgeClient, TheForeignClientGetsServerInfoAndEveryContractTopicAsCdrWithItsIdl) {
  const nlohmann::json report = client_report(1);
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["server"]["name"], "datethin-bridge");
  ASSERT_EQ(report["channels"].size(), dds::topic_types().size());
  for (const nlohmann::json& c : report["channels"]) {
    const auto* type = dds::find_topic_type(c["topic"].get<std::string>());
    ASSERT_NE(type, nullptr) << c.dump();
    EXPECT_EQ(c["encoding"], "cdr");
    EXPECT_EQ(c["schemaEncoding"], "omgidl");
    EXPECT_EQ(c["schemaName"], type->descriptor->m_typename);
  }
}

TEST_F(BridgeClient, SubscribedSamplesDecodeWithTheAdvertisedSchemaAndStopAfterUnsubscribe) {
  const nlohmann::json report = client_report(3);
  ASSERT_TRUE(report.is_object());
  ASSERT_GE(report["decoded"].size(), 3u);
  std::uint64_t previous = 0;
  for (const nlohmann::json& d : report["decoded"]) {
    const std::uint64_t id = std::stoull(d["sample"]["task_id"].get<std::string>());
    EXPECT_GT(id, previous) << "in the order published";
    EXPECT_EQ(d["sample"]["header"]["sequence_number"].get<std::string>(), std::to_string(id));
    previous = id;
  }
  EXPECT_EQ(report["after_unsubscribe"], 0) << "a message came after the unsubscribe";
  EXPECT_TRUE(report["statuses"].empty()) << report["statuses"].dump();
}

}  // namespace
