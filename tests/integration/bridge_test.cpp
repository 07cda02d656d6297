// datethin-bridge against Foxglove's own WebSocket client (@foxglove/ws-protocol in Node,
// tests/node/bridge_client.mjs): serverInfo, every contract topic advertised as CDR with its IDL
// schema, samples published on DDS decoded by the client with that schema, and nothing more once
// it unsubscribed.
#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/dds/sample.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <future>
#include <string>
#include <thread>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {

// A WebSocket client that subscribes to one channel and then never reads a byte: the handshake
// and one masked text frame written by hand (RFC 6455), a receive buffer as small as the kernel
// allows.
class StalledClient {
 public:
  StalledClient(int port, std::uint32_t channel_id) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    const int small = 4096;
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<const sockaddr*>(&to), sizeof to) == 0;
    if (!connected_) return;
    send_all(
        "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n");
    std::string head;
    char c = 0;
    while (head.find("\r\n\r\n") == std::string::npos && ::recv(fd_, &c, 1, 0) == 1) head += c;
    upgraded_ = head.rfind("HTTP/1.1 101", 0) == 0;
    const std::string subscribe = R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":)" +
                                  std::to_string(channel_id) + "}]}";
    const unsigned char mask[4] = {0x12, 0x34, 0x56, 0x78};
    std::string frame{static_cast<char>(0x81), static_cast<char>(0x80 | subscribe.size())};
    frame.append(reinterpret_cast<const char*>(mask), 4);
    for (std::size_t i = 0; i < subscribe.size(); ++i)
      frame += static_cast<char>(subscribe[i] ^ static_cast<char>(mask[i % 4]));
    send_all(frame);
  }
  ~StalledClient() { ::close(fd_); }
  StalledClient(const StalledClient&) = delete;
  StalledClient& operator=(const StalledClient&) = delete;
  [[nodiscard]] bool upgraded() const { return connected_ && upgraded_; }

 private:
  void send_all(const std::string& bytes) const {
    for (std::size_t at = 0; at < bytes.size();) {
      const auto n = ::send(fd_, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
      if (n <= 0) return;
      at += static_cast<std::size_t>(n);
    }
  }
  int fd_;
  bool connected_ = false, upgraded_ = false;
};

class BridgeClient : public testing::Test {
 protected:
  BridgeClient()
      : port_(18000 + domain_.id()),
        bridge_(bin_path("datethin-bridge"),
                {"--port", std::to_string(port_), "--set", "max_client_queue_mib=1"}, domain_.id()),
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
  Probe<datethin_ServiceStatus> status_{participant_};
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

TEST_F(BridgeClient, AClientThatNeverReadsHasItsFramesDroppedCountedAndOthersAreStillServed) {
  const auto* camera = dds::find_topic_type("CameraFrame");
  ASSERT_NE(camera, nullptr);
  std::uint32_t channel = 0;  // the bridge advertises the contract's topics in order, from 1
  for (const auto& type : dds::topic_types()) {
    ++channel;
    if (&type == camera) break;
  }
  // Connected as soon as the bridge listens: retry the connection for a while.
  std::unique_ptr<StalledClient> stalled;
  for (int i = 0; i < 100 && !(stalled && stalled->upgraded()); ++i) {
    stalled = std::make_unique<StalledClient>(port_, channel);
    if (!stalled->upgraded()) std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(stalled && stalled->upgraded()) << bridge_.stderr_text();
  const dds::Writer<datethin_CameraFrame> frames(participant_);
  ASSERT_TRUE(frames.wait_for_matched(1, 20s));
  std::vector<std::uint8_t> pixels(640 * 480 * 3, 128);
  datethin_CameraFrame frame{};
  frame.width_px = 640;
  frame.height_px = 480;
  frame.pixels._buffer = pixels.data();
  frame.pixels._length = frame.pixels._maximum = static_cast<std::uint32_t>(pixels.size());
  frame.pixels._release = false;
  // 900 KiB frames against a 1 MiB queue and a client that takes nothing: well past it in 40.
  for (std::uint64_t i = 1; i <= 40; ++i) {
    frame.header.sequence_number = i;
    frames.write(frame);
    std::this_thread::sleep_for(25ms);
  }
  const auto counted = status_.collect(
      [](const auto& v) {
        return std::any_of(v.begin(), v.end(), [](const auto& s) {
          return dds::get_string(s->service) == "bridge" &&
                 counter(*s, "client_queue_full.CameraFrame") > 0;
        });
      },
      10s);
  ASSERT_FALSE(counted.empty());
  EXPECT_GT(counter(*counted.back(), "client_queue_full.CameraFrame"), 0U);
  EXPECT_GT(counted.back()->dropped, 0U);
  // The stalled client holds nothing up: a client that reads still gets its samples.
  const nlohmann::json report = client_report(2);
  ASSERT_TRUE(report.is_object());
  EXPECT_GE(report["decoded"].size(), 2u);
}

}  // namespace
