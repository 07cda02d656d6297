// datethin-bridge against Foxglove's own WebSocket client (@foxglove/ws-protocol in Node,
// tests/node/bridge_client.mjs, bridge_publish.mjs): serverInfo, every contract topic advertised
// as CDR with its IDL schema and as JSON, samples published on DDS decoded by the client with that
// schema, nothing more once it unsubscribed, the transient-local state for a late subscriber, the
// camera's frames as JPEG with their annotations, the arm's tool paths as a scene, and publishing
// only where allowed.
#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/json.hpp"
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
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <sstream>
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

// Whether something accepts TCP connections on 127.0.0.1:`port` within `timeout` (the bridge
// listens a moment after it starts, longer under the sanitizers).
bool listening(int port, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&to), sizeof to) == 0;
    ::close(fd);
    if (ok) return true;
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

class BridgeClient : public testing::Test {
 protected:
  explicit BridgeClient(std::vector<std::string> extra_args = {})
      : port_(18000 + domain_.id()),
        bridge_(bin_path("datethin-bridge"), bridge_args(port_, std::move(extra_args)),
                domain_.id()),
        participant_(domain_.id()),
        writer_(participant_) {}

  static std::vector<std::string> bridge_args(int port, std::vector<std::string> extra) {
    std::vector<std::string> args{"--port", std::to_string(port), "--set",
                                  "max_client_queue_mib=1"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  // TaskCancel samples with task ids 1, 2, ...
  void publish_cancel(std::uint64_t id) {
    dds::Owned<datethin_TaskCancel> cancel;
    cancel->task_id = id;
    cancel->header.sequence_number = id;
    writer_.write(*cancel);
  }

  nlohmann::json client_report(int count) {
    return client_report("TaskCancel", count, [this](std::uint64_t i) { publish_cancel(i); });
  }

  // bridge_client.mjs subscribed to `topic` until `count` messages, while `publish_one(1)`,
  // `publish_one(2)`, ... run every 50 ms (none when it is empty); its report.
  nlohmann::json client_report(const std::string& topic, int count,
                               const std::function<void(std::uint64_t)>& publish_one) {
    const auto node = find_on_path("node");
    if (!node) {
      ADD_FAILURE() << "no node on PATH: the bridge tests need Node 20";
      return {};
    }
    if (!listening(port_, std::chrono::seconds(20))) {
      ADD_FAILURE() << "the bridge does not listen on " << port_ << ": " << bridge_.stderr_text();
      return {};
    }
    std::atomic<bool> done{false};
    auto client = std::async(std::launch::async, [&] {
      std::string out, err;
      const ExitStatus st = run_to_end(
          *node,
          {source_path("tests/node/bridge_client.mjs"), "ws://127.0.0.1:" + std::to_string(port_),
           topic, std::to_string(count), "30000"},
          std::nullopt, 40s, &out, &err);
      done = true;
      return std::make_pair(st, out + "\n" + err);
    });
    for (std::uint64_t i = 1; publish_one && !done && i < 2000; ++i) {
      publish_one(i);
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
  std::size_t cdr = 0;
  for (const nlohmann::json& c : report["channels"]) {
    if (c["encoding"] != "cdr") continue;
    ++cdr;
    const auto* type = dds::find_topic_type(c["topic"].get<std::string>());
    ASSERT_NE(type, nullptr) << c.dump();
    EXPECT_EQ(c["schemaEncoding"], "omgidl");
    EXPECT_EQ(c["schemaName"], type->descriptor->m_typename);
  }
  EXPECT_EQ(cdr, dds::topic_types().size());
}

TEST_F(BridgeClient, EveryTopicButTheCameraIsAlsoAdvertisedAsJson) {
  const nlohmann::json report = client_report(1);
  ASSERT_TRUE(report.is_object());
  std::vector<std::string> json_topics;
  for (const nlohmann::json& c : report["channels"])
    if (c["encoding"] == "json") json_topics.push_back(c["topic"].get<std::string>());
  for (const auto& type : dds::topic_types()) {
    const bool advertised = std::find(json_topics.begin(), json_topics.end(),
                                      "json/" + std::string(type.name)) != json_topics.end();
    EXPECT_EQ(advertised, type.name != "CameraFrame") << type.name;
  }
}

TEST_F(BridgeClient, JsonChannelsCarryTheSampleAsTheTopicToolWritesIt) {
  const nlohmann::json report =
      client_report("json/TaskCancel", 2, [this](std::uint64_t i) { publish_cancel(1000 + i); });
  ASSERT_TRUE(report.is_object());
  ASSERT_GE(report["decoded"].size(), 2u);
  const nlohmann::json& sample = report["decoded"].back()["sample"];
  EXPECT_GT(sample["task_id"].get<std::uint64_t>(), 1000u);
  EXPECT_TRUE(sample["reason"].is_string());
  EXPECT_TRUE(sample["header"].is_object());
}

TEST_F(BridgeClient, ALateSubscriberGetsTheTransientLocalStateAtOnce) {
  ASSERT_TRUE(writer_.wait_for_matched(1, 20s)) << bridge_.stderr_text();
  for (std::uint64_t id = 501; id <= 505; ++id) publish_cancel(id);
  std::this_thread::sleep_for(1s);  // the bridge has them before the client connects
  const nlohmann::json report = client_report("TaskCancel", 5, {});
  ASSERT_TRUE(report.is_object());
  std::vector<std::string> ids;
  for (const nlohmann::json& d : report["decoded"])
    ids.push_back(d["sample"]["task_id"].get<std::string>());
  EXPECT_THAT(ids, testing::ElementsAre("501", "502", "503", "504", "505"));
  const nlohmann::json as_json = client_report("json/TaskCancel", 5, {});
  ASSERT_TRUE(as_json.is_object());
  EXPECT_EQ(as_json["decoded"].size(), 5u);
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

// The nice value (field 19 of /proc/PID/task/TID/stat) of each of `pid`'s threads.
std::vector<int> thread_nice_values(pid_t pid) {
  std::vector<int> out;
  const std::string tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& t : std::filesystem::directory_iterator(tasks)) {
    std::ifstream in(t.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // after "pid (comm) "
    std::string field;
    for (int i = 3; i <= 19 && fields >> field; ++i) {
      if (i == 19) out.push_back(std::stoi(field));
    }
  }
  return out;
}

TEST_F(BridgeClient, TheBridgesWorkYieldsTheCpuToTheStack) {
  ASSERT_TRUE(writer_.wait_for_matched(1, 20s)) << bridge_.stderr_text();  // it runs
  const std::vector<int> nice = thread_nice_values(bridge_.pid());
  // The loop thread (frames to JPEG, samples to JSON) and the WebSocket I/O thread it started.
  EXPECT_GE(std::count(nice.begin(), nice.end(), 10), 2) << testing::PrintToString(nice);
}

// The camera, perception and the arm as Foxglove's types: what the bridge makes of the contract.
class BridgeViews : public BridgeClient {
 protected:
  static constexpr std::uint32_t kWidth = 64, kHeight = 48;

  BridgeViews() : pixels_(std::size_t{kWidth} * kHeight * 3, 90) {
    dds::set_string(frame_->camera_id, "cam-t");
    frame_->width_px = kWidth;
    frame_->height_px = kHeight;
    frame_->encoding = datethin_ENCODING_BGR8;
    frame_->intrinsics = {100.0, 100.0, 32.0, 24.0, {}};
    frame_->camera_pose.orientation.w = 1.0;  // looking along the base's z
    dds::borrow(frame_->pixels, pixels_.data(), pixels_.size());
  }

  void publish_frame(std::uint64_t sequence) {
    frame_->frame_sequence = sequence;
    frame_->header.sequence_number = sequence;
    frame_->header.wall_time_ns = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(sequence);
    frames_.write(*frame_);
  }

  std::vector<std::uint8_t> pixels_;
  dds::Owned<datethin_CameraFrame> frame_;
  dds::Writer<datethin_CameraFrame> frames_{participant_};
};

TEST_F(BridgeViews, CameraFramesComeAsJpegCompressedImagesWithTheirWallTime) {
  const nlohmann::json report = client_report("/camera/cam-t/image/compressed", 2,
                                              [this](std::uint64_t i) { publish_frame(i); });
  ASSERT_TRUE(report.is_object());
  ASSERT_GE(report["decoded"].size(), 2u);
  const nlohmann::json& image = report["decoded"].back()["sample"];
  EXPECT_EQ(image["format"], "jpeg");
  EXPECT_EQ(image["frame_id"], "cam-t");
  const auto jpeg = dds::base64_decode(image["data"].get<std::string>());
  ASSERT_GE(jpeg.size(), 4u);
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8) << "a JPEG starts with SOI";
  // The frame's own wall time (as a double in JavaScript: to within a microsecond here).
  EXPECT_NEAR(image["source_wall_time_ns"].get<double>(), 1.7e18, 1e3);
}

TEST_F(BridgeViews, ATaskIsDrawnOnItsFrameWithTheBoxAndTheBundlingPoint) {
  ASSERT_TRUE(frames_.wait_for_matched(1, 20s)) << bridge_.stderr_text();
  publish_frame(7);
  const dds::Writer<datethin_TaskParameters> tasks(participant_);
  ASSERT_TRUE(tasks.wait_for_matched(1, 20s));
  const nlohmann::json report = client_report("/camera/cam-t/annotations", 2, [&](std::uint64_t i) {
    dds::Owned<datethin_TaskParameters> t;
    t->task_id = i;
    dds::set_string(t->camera_id, "cam-t");
    t->frame_sequence = 7;
    t->bundling_point_px = {20.0, 10.0};
    const double corners[4][2] = {{10, 5}, {30, 5}, {30, 40}, {10, 40}};
    for (int c = 0; c < 4; ++c) t->box_corners_px[c] = {corners[c][0], corners[c][1]};
    tasks.write(*t);
  });
  ASSERT_TRUE(report.is_object());
  ASSERT_GE(report["decoded"].size(), 2u);
  const nlohmann::json& a = report["decoded"].back()["sample"];
  ASSERT_EQ(a["points"].size(), 1u);
  EXPECT_EQ(a["points"][0]["points"].size(), 4u);
  EXPECT_EQ(a["points"][0]["points"][2], (nlohmann::json{{"x", 30.0}, {"y", 40.0}}));
  ASSERT_EQ(a["circles"].size(), 1u) << "the bundling point; no cut yet";
  EXPECT_EQ(a["circles"][0]["position"], (nlohmann::json{{"x", 20.0}, {"y", 10.0}}));
}

TEST_F(BridgeViews, TheArmsToolPathIsASceneOfPlanAgainstExecution) {
  const dds::Writer<datethin_Trajectory> plans(participant_);
  const dds::Writer<datethin_ArmState> arms(participant_);
  ASSERT_TRUE(plans.wait_for_matched(1, 20s)) << bridge_.stderr_text();
  ASSERT_TRUE(arms.wait_for_matched(1, 20s));
  dds::Owned<datethin_Trajectory> plan;
  plan->task_id = 5;
  plan->goal_m = {1.0, 0.0, 1.2};
  std::vector<datethin_Waypoint> waypoints(3);
  for (std::size_t i = 0; i < waypoints.size(); ++i)
    waypoints[i].position_m = {0.5 + 0.25 * static_cast<double>(i), 0.0, 1.2};
  dds::borrow(plan->waypoints, waypoints.data(), waypoints.size());
  plans.write(*plan);
  std::this_thread::sleep_for(500ms);  // the plan is there before the arm takes it
  const nlohmann::json report = client_report("/arm/arm-t/tool_paths", 2, [&](std::uint64_t i) {
    dds::Owned<datethin_ArmState> s;
    dds::set_string(s->arm_id, "arm-t");
    s->active_task_id = 5;
    s->tool_pose.position_m = {0.5 + 0.01 * static_cast<double>(i), 0.0, 1.2};
    arms.write(*s);
  });
  ASSERT_TRUE(report.is_object());
  ASSERT_GE(report["decoded"].size(), 2u);
  const nlohmann::json& scene = report["decoded"].back()["sample"];
  ASSERT_EQ(scene["entities"].size(), 2u);
  const nlohmann::json& planned = scene["entities"][0];
  EXPECT_EQ(planned["id"], "planned");
  EXPECT_EQ(planned["lines"][0]["points"].size(), 3u);
  EXPECT_EQ(planned["spheres"][0]["pose"]["position"],
            (nlohmann::json{{"x", 1.0}, {"y", 0.0}, {"z", 1.2}}));
  EXPECT_EQ(planned["metadata"][0]["value"], "5");
  const nlohmann::json& executed = scene["entities"][1];
  EXPECT_EQ(executed["id"], "executed");
  EXPECT_GE(executed["lines"][0]["points"].size(), 2u) << "the path grows with each ArmState";
}

// A Foxglove client publishing through the bridge: bridge_publish.mjs's report.
nlohmann::json publish_report(int port, const std::string& topic, const std::string& message) {
  const auto node = find_on_path("node");
  if (!node) {
    ADD_FAILURE() << "no node on PATH: the bridge tests need Node 20";
    return {};
  }
  if (!listening(port, std::chrono::seconds(20))) {
    ADD_FAILURE() << "the bridge does not listen on " << port;
    return {};
  }
  std::string out, err;
  const ExitStatus st =
      run_to_end(*node,
                 {source_path("tests/node/bridge_publish.mjs"),
                  "ws://127.0.0.1:" + std::to_string(port), topic, "json", message, "3"},
                 std::nullopt, 40s, &out, &err);
  if (!st.exited || st.code != 0) {
    ADD_FAILURE() << "bridge_publish.mjs exited " << st.code << ": " << out << err;
    return {};
  }
  return nlohmann::json::parse(out.substr(0, out.find('\n')));
}

TEST_F(BridgeClient, ClientsCannotPublishUnlessAllowed) {
  ASSERT_TRUE(writer_.wait_for_matched(1, 20s)) << bridge_.stderr_text();  // the bridge listens
  Probe<datethin_SafetyStop> stops(participant_);
  const nlohmann::json report =
      publish_report(port_, "SafetyStop", R"({"source":"page","command":"SAFETY_HOLD"})");
  ASSERT_TRUE(report.is_object());
  EXPECT_THAT(report["capabilities"].dump(), testing::Not(testing::HasSubstr("clientPublish")));
  ASSERT_FALSE(report["statuses"].empty());
  EXPECT_EQ(report["statuses"][0]["level"], 2);
  EXPECT_TRUE(stops.collect([](const auto& v) { return !v.empty(); }, 1s).empty());
}

class BridgePublishing : public BridgeClient {
 protected:
  BridgePublishing() : BridgeClient({"--allow-publish"}) {}
};

TEST_F(BridgePublishing, AClientsSafetyStopReachesDdsStampedByTheBridge) {
  ASSERT_TRUE(writer_.wait_for_matched(1, 20s)) << bridge_.stderr_text();
  Probe<datethin_SafetyStop> stops(participant_);
  const nlohmann::json report = publish_report(
      port_, "SafetyStop", R"({"source":"page","command":"SAFETY_HOLD","reason":"test"})");
  ASSERT_TRUE(report.is_object());
  EXPECT_THAT(report["capabilities"].dump(), testing::HasSubstr("clientPublish"));
  EXPECT_TRUE(report["statuses"].empty()) << report["statuses"].dump();
  const auto got = stops.collect([](const auto& v) { return !v.empty(); }, 10s);
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(dds::get_string(got.back()->source), "page");
  EXPECT_EQ(got.back()->command, datethin_SAFETY_HOLD);
  EXPECT_EQ(dds::get_string(got.back()->header.producer), "bridge");
}

TEST_F(BridgePublishing, OtherTopicsAndMalformedMessagesAreRefusedWithAStatus) {
  ASSERT_TRUE(writer_.wait_for_matched(1, 20s)) << bridge_.stderr_text();
  const nlohmann::json other = publish_report(port_, "Trajectory", R"({"task_id":1})");
  ASSERT_TRUE(other.is_object());
  ASSERT_FALSE(other["statuses"].empty());
  EXPECT_THAT(other["statuses"][0]["message"].get<std::string>(),
              testing::HasSubstr("not allowed"));
  const nlohmann::json bad = publish_report(port_, "TaskCancel", R"({"task_id":"seven"})");
  ASSERT_TRUE(bad.is_object());
  ASSERT_FALSE(bad["statuses"].empty());
  EXPECT_EQ(bad["statuses"][0]["level"], 2);
  EXPECT_THAT(bad["statuses"][0]["message"].get<std::string>(), testing::HasSubstr("TaskCancel"));
}

}  // namespace
