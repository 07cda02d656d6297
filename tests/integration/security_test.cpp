// DDS Security (deploy/security, docs/security.md) on real topics: a secure stack started by
// `datethin-launch --secure` (bunch-generator -> sensor-fusion, each with its own identity) serves
// an authenticated reader while an unauthenticated participant (the plain loopback config) reads
// no CameraFrame and sees no writer; MetaParameters published by an unauthenticated participant
// never reach the secure tdmp-planner, while the same sample from meta-mapper's identity does; and
// sensor-fusion's identity may publish its TaskParameters but not a Trajectory; a certificate of
// another CA cannot join; and the whole compose list runs on its grants.
//
// This test process itself joins as the `operator` identity (reads every topic), so it observes
// the secure stack with DDS matched statuses instead of sleeps.
#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/dds/waitset.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <string>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// Takes valid samples from `reader` until `done(samples)` holds or `timeout` passes.
template <class T>
std::vector<dds::Owned<T>> collect(
    const dds::Participant& p, const dds::Reader<T>& reader,
    const std::function<bool(const std::vector<dds::Owned<T>>&)>& done,
    std::chrono::milliseconds timeout) {
  dds::WaitSet ws(p.handle());
  dds::ReadCondition rc(reader.handle());
  ws.attach(rc.handle(), 1);
  std::vector<dds::Owned<T>> got;
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    for (auto& s : reader.take()) {
      if (s.valid()) got.push_back(std::move(s.data));
    }
    if (done(got)) return got;
    const auto left = until - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return got;
    (void)ws.wait(std::chrono::duration_cast<std::chrono::nanoseconds>(left));
  }
}

// The build's security folder (CA, identities, signed governance and permissions), made by the
// shipped script from the shipped grants table (tests/integration/CMakeLists.txt); the
// environment may point elsewhere (DATETHIN_TEST_SECURITY_DIR).
class SecureStack : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* env = std::getenv("DATETHIN_TEST_SECURITY_DIR");
    dir_ = env != nullptr && *env != '\0' ? env : DATETHIN_TEST_SECURITY_DIR;
    ASSERT_TRUE(fs::exists(dir_ / "identities" / "operator" / "security.xml"))
        << dir_
        << ": no security folder (build the topic_tests target, or run "
           "deploy/security/make-security.sh DIR)";
    work_dir_.emplace(std::string("datethin-security-") +
                      ::testing::UnitTest::GetInstance()->current_test_info()->name());
    work_ = work_dir_->path();
    // This process joins as the operator (after DomainLease pointed it at the loopback config).
    ::setenv("CYCLONEDDS_URI", identity_uri("operator").c_str(), 1);
    participant_ = std::make_unique<dds::Participant>(domain_.id());
  }
  void TearDown() override {
    participant_.reset();
    ::setenv("CYCLONEDDS_URI", loopback_config_uri().c_str(), 1);
    if (work_dir_) work_dir_->keep_if_failed();
  }

  // CYCLONEDDS_URI of a program running as `identity`: the loopback config plus its fragment.
  [[nodiscard]] std::string identity_uri(const std::string& identity) const {
    return loopback_config_uri() + ",file://" +
           (dir_ / "identities" / identity / "security.xml").string();
  }
  [[nodiscard]] LaunchOptions as(const std::string& identity) const {
    return LaunchOptions{.netns = "", .dds_config_uri = identity_uri(identity)};
  }

  DomainLease domain_;
  fs::path dir_;  // the security folder (shared, read only)
  std::optional<datethin::test_support::TempDir> work_dir_;
  fs::path work_;  // this test's own files
  std::unique_ptr<dds::Participant> participant_;
};

TEST_F(SecureStack, UnauthenticatedParticipantReadsNoCameraFrame) {
  // The unauthenticated reader listens from before the stack starts to after it delivered.
  Process intruder(bin_path("datethin-topic"),
                   {"echo", "CameraFrame", "--count", "1", "--timeout", "60"}, domain_.id());
  dds::Reader<datethin_CameraFrame> frames(*participant_);
  dds::Reader<datethin_TaskParameters> parameters(*participant_);
  Process stack(
      bin_path("datethin-launch"),
      {"--secure", dir_.string(), "--only", "bunch-generator,sensor-fusion", "--extra",
       "bunch-generator=--count 1000 --rate 2 --width 320 --height 240 --outcome-timeout 600"},
      domain_.id());
  ASSERT_TRUE(frames.wait_for_matched(1, 30s)) << stack.stdout_text();
  // The authenticated side works: frames arrive, and sensor-fusion (its own identity) reads them
  // and publishes task parameters.
  const auto got = collect<datethin_CameraFrame>(
      *participant_, frames, [](const auto& v) { return v.size() >= 2; }, 30s);
  EXPECT_GE(got.size(), 2U) << stack.stdout_text();
  const auto tasks = collect<datethin_TaskParameters>(
      *participant_, parameters, [](const auto& v) { return !v.empty(); }, 30s);
  EXPECT_FALSE(tasks.empty()) << stack.stdout_text();

  // Meanwhile the plain participant saw no writer of any topic and read nothing.
  std::string listing;
  const auto list =
      run_to_end(bin_path("datethin-topic"), {"list", "--wait", "3"}, domain_.id(), 20s, &listing);
  EXPECT_TRUE(list.exited && list.code == 0) << listing;
  const std::regex camera_line(R"((^|\n)CameraFrame +\S+ +\S+ +(\d+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(listing, m, camera_line)) << listing;
  EXPECT_EQ(m[2].str(), "0") << "an unauthenticated participant discovered a CameraFrame writer\n"
                             << listing;
  // It listened all along (--count 1 would have ended it at the first sample): stop it now.
  ASSERT_TRUE(intruder.running()) << intruder.stdout_text() << intruder.stderr_text();
  const auto intruder_end = intruder.stop();
  EXPECT_TRUE(intruder_end.exited && intruder_end.code == 0) << intruder.stderr_text();
  EXPECT_EQ(intruder.stdout_text(), "") << "an unauthenticated participant read a CameraFrame";

  const auto st = stack.stop(10000ms);
  EXPECT_TRUE(st.exited && st.code == 0) << stack.stdout_text();
}

TEST_F(SecureStack, UnauthenticatedMetaParametersNeverReachThePlanner) {
  dds::Reader<datethin_MetaParameters> meta(*participant_);
  dds::Reader<datethin_Trajectory> trajectories(*participant_);
  dds::Reader<datethin_TaskOutcome> outcomes(*participant_);
  Process planner(bin_path("tdmp-planner"), {}, domain_.id(), as("tdmp-planner"));
  ASSERT_TRUE(trajectories.wait_for_matched(1, 30s)) << planner.stderr_text();
  ASSERT_TRUE(outcomes.wait_for_matched(1, 30s)) << planner.stderr_text();

  // A thinning goal well inside the arm's reach (the motion tests' goal A).
  const auto sample = [](std::uint64_t task_id) {
    return R"({"task_id": )" + std::to_string(task_id) +
           R"(, "revision": 1, "kind": "TASK_THINNING", "model_id": "security-test", "in_domain": true,
               "remaining_length_cm": 15.0, "cut_direction": {"x": 0, "y": 0, "z": -1},
               "goal_m": {"x": 0.85, "y": 0.12, "z": 1.35}, "bundling_point_m": {"x": 0.85, "y": 0.12, "z": 1.5}})";
  };
  constexpr std::uint64_t kIntruderTask = 7001, kMapperTask = 7002;
  std::string err;
  const auto intruder =
      run_to_end(bin_path("datethin-topic"),
                 {"pub", "MetaParameters", sample(kIntruderTask), "--count", "20", "--rate", "10"},
                 domain_.id(), 30s, nullptr, &err);
  ASSERT_TRUE(intruder.exited && intruder.code == 0) << "the plain publisher itself runs: " << err;
  // The same sample from meta-mapper's identity reaches the planner (the control).
  const auto mapper = run_to_end(
      bin_path("datethin-topic"),
      {"pub", "MetaParameters", sample(kMapperTask), "--wait-matched", "2", "--timeout", "30"},
      domain_.id(), 40s, nullptr, &err, as("meta-mapper"));
  ASSERT_TRUE(mapper.exited && mapper.code == 0) << err;

  const auto planned = collect<datethin_Trajectory>(
      *participant_, trajectories, [&](const auto& v) { return has_task(v, kMapperTask); }, 20s);
  const auto ended = collect<datethin_TaskOutcome>(
      *participant_, outcomes, [](const auto&) { return true; }, 0ms);
  EXPECT_TRUE(has_task(planned, kMapperTask) || has_task(ended, kMapperTask))
      << "the planner answered meta-mapper's sample\n"
      << planner.stderr_text();
  const auto seen = collect<datethin_MetaParameters>(
      *participant_, meta, [](const auto&) { return true; }, 0ms);
  EXPECT_TRUE(has_task(seen, kMapperTask));
  EXPECT_FALSE(has_task(seen, kIntruderTask))
      << "an unauthenticated MetaParameters sample got into the stack";
  EXPECT_FALSE(has_task(planned, kIntruderTask));
  EXPECT_FALSE(has_task(ended, kIntruderTask));
  EXPECT_THAT(planner.stderr_text(),
              testing::Not(testing::HasSubstr(std::to_string(kIntruderTask))))
      << planner.stderr_text();

  const auto st = planner.stop();
  EXPECT_TRUE(st.exited && st.code == 0) << planner.stderr_text();
}

TEST_F(SecureStack, AnIdentityCannotPublishATopicItIsNotGranted) {
  dds::Reader<datethin_Trajectory> trajectories(*participant_);
  dds::Reader<datethin_TaskParameters> parameters(*participant_);
  std::string err;
  // sensor-fusion's permissions grant TaskParameters ...
  const auto granted = run_to_end(bin_path("datethin-topic"),
                                  {"pub", "TaskParameters", R"({"task_id": 9001, "revision": 1})",
                                   "--wait-matched", "1", "--timeout", "30"},
                                  domain_.id(), 40s, nullptr, &err, as("sensor-fusion"));
  EXPECT_TRUE(granted.exited && granted.code == 0) << err;
  EXPECT_TRUE(
      has_task(collect<datethin_TaskParameters>(
                   *participant_, parameters, [](const auto& v) { return has_task(v, 9001); }, 10s),
               9001));
  // ... and not Trajectory: creating the writer is refused, with DDS Security's return code.
  err.clear();
  const auto refused = run_to_end(bin_path("datethin-topic"),
                                  {"pub", "Trajectory", R"({"task_id": 9002, "revision": 1})"},
                                  domain_.id(), 40s, nullptr, &err, as("sensor-fusion"));
  EXPECT_TRUE(refused.exited);
  EXPECT_EQ(refused.code, 1) << err;
  EXPECT_THAT(err, testing::HasSubstr("Not Allowed By Security"));
  EXPECT_TRUE(collect<datethin_Trajectory>(
                  *participant_, trajectories, [](const auto&) { return false; }, 2s)
                  .empty());
  // The operator may not publish a stage's output either (it sends only the operator's commands).
  err.clear();
  const auto operator_refused =
      run_to_end(bin_path("datethin-topic"), {"pub", "Trajectory", R"({"task_id": 9003})"},
                 domain_.id(), 40s, nullptr, &err, as("operator"));
  EXPECT_EQ(operator_refused.code, 1) << err;
}

TEST_F(SecureStack, TheBridgeIsReadOnlyUnlessItRunsAsThePublisher) {
  dds::Reader<datethin_ServiceStatus> status(*participant_);
  // As `bridge`, asked to publish: its SafetyStop writer is refused at start-up.
  std::string err;
  const auto refused = run_to_end(bin_path("datethin-bridge"), {"--port", "0", "--allow-publish"},
                                  domain_.id(), 40s, nullptr, &err, as("bridge"));
  EXPECT_TRUE(refused.exited);
  EXPECT_NE(refused.code, 0);
  EXPECT_THAT(err, testing::HasSubstr("Not Allowed By Security"));
  // As `bridge`, read-only, and as `bridge-publisher` with publishing: both run.
  Process reader(bin_path("datethin-bridge"), {"--port", "0", "--instance", "bridge-ro"},
                 domain_.id(), as("bridge"));
  Process publisher(bin_path("datethin-bridge"),
                    {"--port", "0", "--instance", "bridge-rw", "--allow-publish"}, domain_.id(),
                    as("bridge-publisher"));
  std::set<std::string> running;
  (void)collect<datethin_ServiceStatus>(
      *participant_, status,
      [&](const auto& v) {
        for (const auto& s : v)
          if (s->state == datethin_SERVICE_RUNNING)
            running.insert(std::string(dds::get_string(s->instance)));
        return running.size() == 2;
      },
      30s);
  EXPECT_THAT(running, testing::ElementsAre("bridge-ro", "bridge-rw"))
      << reader.stderr_text() << publisher.stderr_text();
}

TEST_F(SecureStack, ACertificateFromAnotherCaCannotJoin) {
  // A second, independent security folder made by the same script: a different CA, and an
  // identity with sensor-fusion's name and grants.
  const fs::path rogue = work_ / "rogue";
  std::ofstream(work_ / "grants")
      << "sensor-fusion TaskParameters,TaskOutcome,ServiceStatus CameraFrame,SonarReading\n";
  std::string out, err;
  const auto made =
      run_to_end("/bin/bash",
                 {source_path("deploy/security/make-security.sh"), "--table",
                  (work_ / "grants").string(), "--compose", "/dev/null", rogue.string()},
                 std::nullopt, 120s, &out, &err);
  ASSERT_TRUE(made.exited && made.code == 0) << out << err;
  dds::Reader<datethin_TaskParameters> parameters(*participant_);
  // Its "sensor-fusion" creates its participant and writer (its own CA signed its permissions),
  // but the stack's participants refuse its handshake: no reader ever matches.
  err.clear();
  const auto st = run_to_end(
      bin_path("datethin-topic"),
      {"pub", "TaskParameters", R"({"task_id": 9101})", "--wait-matched", "1", "--timeout", "5"},
      domain_.id(), 30s, nullptr, &err,
      LaunchOptions{
          .netns = "",
          .dds_config_uri = loopback_config_uri() + ",file://" +
                            (rogue / "identities" / "sensor-fusion" / "security.xml").string()});
  EXPECT_EQ(st.code, 3) << "no reader matched within the timeout\n" << err;
  EXPECT_FALSE(has_task(collect<datethin_TaskParameters>(
                            *participant_, parameters, [](const auto&) { return false; }, 1s),
                        9101));
}

TEST_F(SecureStack, EveryComposeServiceRunsOnItsGrantsAndABunchReachesAnOutcome) {
  // The whole compose list, each service with its own identity: a service whose readers or
  // writers the grants table misses fails at start-up, so every one reaching RUNNING checks the
  // table against the code; one bunch then travels the whole chain to a TaskOutcome.
  dds::Reader<datethin_ServiceStatus> status(*participant_);
  dds::Reader<datethin_TaskOutcome> outcomes(*participant_);
  // A third CameraFrame, SonarReading and BunchTruth reader (with sensor-fusion's or arm-sim's and
  // the recorder's): the generator, whose batch of one is over in half a second, starts only once
  // this participant's handshake with it is done, so its ServiceStatus is seen before it exits
  // (secure discovery can take longer than its run).
  dds::Reader<datethin_CameraFrame> frames(*participant_);
  dds::Reader<datethin_SonarReading> sonar(*participant_);
  dds::Reader<datethin_BunchTruth> truth(*participant_);
  const std::string recording = (work_ / "recording.db").string();
  Process stack(
      bin_path("datethin-launch"),
      {"--secure", dir_.string(), "--extra", "recorder=--out " + recording, "--extra",
       "meta-mapper=--models " + source_path("models"), "--extra", "arm-sim=--rate-factor 10",
       "--extra",
       "bunch-generator=--count 1 --width 320 --height 240 --wait-matched 3 --outcome-timeout 120"},
      domain_.id());
  const std::vector<std::string> services{"recorder",     "sensor-fusion", "meta-mapper",
                                          "tdmp-planner", "arm-sim",       "bunch-generator"};
  std::set<std::string> running;
  (void)collect<datethin_ServiceStatus>(
      *participant_, status,
      [&](const auto& v) {
        for (const auto& s : v) {
          // STOPPING counts too: the generator's batch of one takes well under a second, and
          // ServiceStatus keeps the newest state per instance, so its RUNNING may be replaced
          // before this reader takes it. A service refused at start-up reaches neither.
          if (s->state == datethin_SERVICE_RUNNING || s->state == datethin_SERVICE_STOPPING) {
            running.insert(std::string(dds::get_string(s->service)));
          }
        }
        return running.size() >= services.size();
      },
      60s);
  for (const auto& name : services)
    EXPECT_TRUE(running.count(name)) << name << " never ran\n" << stack.stdout_text();
  const auto ended = collect<datethin_TaskOutcome>(
      *participant_, outcomes, [](const auto& v) { return has_task(v, 1); }, 90s);
  EXPECT_TRUE(has_task(ended, 1)) << "bunch 1 ended in no TaskOutcome\n" << stack.stdout_text();
  EXPECT_THAT(stack.stdout_text(), testing::Not(testing::HasSubstr("Not Allowed By Security")))
      << stack.stdout_text();
  const auto st = stack.stop(10000ms);
  EXPECT_TRUE(st.exited) << stack.stdout_text();
}

}  // namespace
