// The recorder against real topics: every topic type recorded, replayed, received byte-equal and
// in order; a kill -9 leaves a readable file; status, shutdown and bad config.
#include "datethin/dds/contract.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/recording/recording.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <thread>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {
constexpr int kPerTopic = 3;
const std::map<std::string, std::string> kKeyField = {
    {"CameraFrame", "camera_id"},  {"SonarReading", "sensor_id"}, {"BunchTruth", "bunch_id"},
    {"TaskParameters", "task_id"}, {"ThrowRequest", "task_id"},   {"MetaParameters", "task_id"},
    {"Trajectory", "task_id"},     {"TaskOutcome", "task_id"},    {"TaskCancel", "task_id"},
    {"ArmState", "arm_id"},        {"SafetyStop", "source"},      {"ServiceStatus", "service"}};

nlohmann::json sample_json(const std::string& topic, int i) {
  nlohmann::json j{
      {"header",
       {{"producer", "roundtrip-test"}, {"sequence_number", i + 1}, {"source_time_ns", 1000 + i}}}};
  if (const auto k = kKeyField.find(topic); k != kKeyField.end()) {
    if (k->second == "task_id" || k->second == "bunch_id") {
      j[k->second] = 100 + i;
    } else {
      j[k->second] = "key-" + std::to_string(i);
    }
  }
  if (topic == "CameraFrame")
    j["pixels"] = dds::base64_encode(std::vector<std::uint8_t>(3000, static_cast<std::uint8_t>(i)));
  if (topic == "Trajectory")
    j["waypoints"] = nlohmann::json::array({{{"t_s", 0.1 * i}}, {{"t_s", 0.2}}});
  return j;
}

// Best-effort topics (ArmState, SimClock) may lose samples under load by design: what arrives must
// be byte-equal and in order (a subsequence of what was sent), and something must arrive.
bool best_effort(const std::string& topic) {
  const auto* t = dds::find_topic_type(topic);
  return t->profile == dds::QosProfile::arm_state || t->profile == dds::QosProfile::clock;
}

::testing::AssertionResult same_in_order(const std::string& topic,
                                         const std::vector<std::vector<std::uint8_t>>& got,
                                         const std::vector<std::vector<std::uint8_t>>& sent) {
  if (!best_effort(topic)) {
    if (got == sent) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << topic << ": " << got.size() << " samples, not byte-equal to the " << sent.size()
           << " sent";
  }
  std::size_t j = 0;
  for (const auto& g : got) {
    while (j < sent.size() && sent[j] != g) ++j;
    if (j == sent.size())
      return ::testing::AssertionFailure() << topic << ": a sample out of order or altered";
    ++j;
  }
  if (got.empty()) return ::testing::AssertionFailure() << topic << ": nothing arrived";
  return ::testing::AssertionSuccess();
}

// Each test's files live in its own temporary directory.
class Recorder : public datethin::test_support::TempDirTest {
 protected:
  [[nodiscard]] std::string temp_file(const std::string& name) const {
    return (temp_dir_ / (name + ".db")).string();
  }
};

}  // namespace

TEST_F(Recorder, RecordsEveryTopicAndReplaysByteEqualInOrder) {
  DomainLease domain;
  const std::string file = temp_file("roundtrip");
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> sent;
  {
    const dds::Participant participant(domain.id());
    std::vector<std::unique_ptr<dds::RawWriter>> writers;
    for (const auto& t : dds::topic_types())
      writers.push_back(std::make_unique<dds::RawWriter>(participant, t));
    Process rec(bin_path("recorder"), {"record", "--out", file}, domain.id());
    for (const auto& w : writers)
      ASSERT_TRUE(w->wait_for_matched(1, 20s)) << w->topic().type().name;
    for (int i = 0; i < kPerTopic; ++i) {
      for (const auto& w : writers) {
        const auto& type = w->topic().type();
        dds::ErasedSample s(type);
        type.from_json(sample_json(std::string(type.name), i), s.get());
        const auto bytes = dds::serialize_sample(type, s.get());
        w->write(bytes);
        sent[std::string(type.name)].push_back(bytes);
      }
      std::this_thread::sleep_for(30ms);
    }
    for (const auto& w : writers) dds_wait_for_acks(w->handle(), DDS_SECS(5));
    // Wait until the recorder has written what it received (its ServiceStatus counters).
    std::this_thread::sleep_for(500ms);
    const auto st = rec.stop();
    EXPECT_TRUE(st.exited);
    EXPECT_EQ(st.code, 0) << rec.stderr_text();
  }

  // The file holds every sample we sent, byte for byte, in order.
  {
    const recording::Reader reader(file);
    std::map<std::string, std::vector<std::vector<std::uint8_t>>> recorded;
    reader.for_each({}, 0, [&](const recording::Sample& s) {
      if (s.writer.rfind("roundtrip-test/", 0) == 0) recorded[s.topic].push_back(s.bytes);
      return true;
    });
    for (const auto& [topic, bytes] : sent)
      EXPECT_TRUE(same_in_order(topic, recorded[topic], bytes));
  }

  // Replayed onto the topics, they arrive byte-equal and in order.
  const dds::Participant participant(domain.id());
  std::vector<std::unique_ptr<dds::RawReader>> readers;
  for (const auto& t : dds::topic_types())
    readers.push_back(std::make_unique<dds::RawReader>(participant, t));
  Process play(bin_path("recorder"), {"play", file, "--wait-matched", "1", "--rate", "1"},
               domain.id());
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> received;
  const bool all = wait_until(
      [&] {
        for (const auto& r : readers) {
          for (auto& s : r->take()) {
            if (dds::get_string(s.header.producer) == "roundtrip-test") {
              received[std::string(r->topic().type().name)].push_back(std::move(s.bytes));
            }
          }
        }
        for (const auto& [topic, bytes] : sent) {
          if (received[topic].size() < (best_effort(topic) ? 1 : bytes.size())) return false;
        }
        return true;
      },
      30s);
  EXPECT_TRUE(all);
  for (const auto& [topic, bytes] : sent) EXPECT_TRUE(same_in_order(topic, received[topic], bytes));
  const auto st = play.wait_for_exit(30s);
  ASSERT_TRUE(st.has_value()) << play.stderr_text();
  EXPECT_EQ(st->code, 0) << play.stderr_text();
}

TEST_F(Recorder, KillNineLeavesAReadableFile) {
  DomainLease domain;
  const std::string file = temp_file("kill9");
  const dds::Participant participant(domain.id());
  dds::Writer<datethin_TaskCancel> writer(participant);
  Process rec(bin_path("recorder"), {"record", "--out", file, "--topics", "TaskCancel"},
              domain.id());
  ASSERT_TRUE(writer.wait_for_matched(1, 20s));
  dds::Owned<datethin_TaskCancel> cancel;
  for (int i = 0; i < 200; ++i) {
    cancel->task_id = static_cast<std::uint64_t>(i + 1);
    writer.write(*cancel);
    std::this_thread::sleep_for(2ms);
  }
  std::this_thread::sleep_for(400ms);  // a few batch periods: most samples are committed
  rec.kill9();

  std::string out;
  const auto st = run_to_end(bin_path("recorder"), {"info", file}, domain.id(), 20s, &out);
  EXPECT_EQ(st.code, 0) << out;
  EXPECT_THAT(out, testing::HasSubstr("TaskCancel"));
  EXPECT_THAT(out, testing::HasSubstr("complete: no"));
  const recording::Reader reader(file);
  std::uint64_t count = 0;
  for (const auto& t : reader.topics()) {
    if (t.name == "TaskCancel") count = t.count;
  }
  // At most the batch in flight (about 100 ms) may be lost; all 200 were sent 400 ms before.
  EXPECT_GT(count, 150u);
  EXPECT_LE(count, 200u);
}

TEST_F(Recorder, PublishesStatusAndStopsCleanlyOnSigint) {
  DomainLease domain;
  const std::string file = temp_file("status");
  const dds::Participant participant(domain.id());
  Probe<datethin_ServiceStatus> status(participant);
  Process rec(bin_path("recorder"), {"record", "--out", file, "--instance", "rec-7"}, domain.id());
  const auto running = status.collect(
      [](const auto& v) {
        for (const auto& s : v) {
          if (s->state == datethin_SERVICE_RUNNING && dds::get_string(s->instance) == "rec-7")
            return true;
        }
        return false;
      },
      20s);
  ASSERT_FALSE(running.empty());
  EXPECT_EQ(dds::get_string(running.back()->service), "recorder");

  const auto st = rec.stop(5000ms);
  EXPECT_TRUE(st.exited);
  EXPECT_EQ(st.code, 0);
  EXPECT_LT(rec.last_stop_duration(), 2000ms);  // the contract: clean stop within 2 s
}

TEST_F(Recorder, BadConfigNamesTheKeyAndExitsTwo) {
  DomainLease domain;
  const auto path = temp_dir_ / "bad-config.json";
  std::ofstream(path) << R"({"batch_period_seconds": 0.2})";
  std::string err;
  const auto st = run_to_end(bin_path("recorder"),
                             {"--config", path.string(), "record", "--out", temp_file("badcfg")},
                             domain.id(), 20s, nullptr, &err);
  EXPECT_EQ(st.code, 2);
  EXPECT_THAT(err, testing::HasSubstr("unknown key 'batch_period_seconds'"));
}

TEST_F(Recorder, InfoOnAMissingOrForeignFileFailsWithTheReason) {
  DomainLease domain;
  std::string err;
  auto st = run_to_end(bin_path("recorder"), {"info", "/nonexistent/x.db"}, domain.id(), 10s,
                       nullptr, &err);
  EXPECT_EQ(st.code, 1);
  EXPECT_THAT(err, testing::HasSubstr("no such file"));
  const auto junk = temp_dir_ / "junk.db";
  std::ofstream(junk) << "this is not a database";
  st = run_to_end(bin_path("recorder"), {"info", junk.string()}, domain.id(), 10s, nullptr, &err);
  EXPECT_EQ(st.code, 1);
  EXPECT_THAT(err, testing::HasSubstr(junk.string()));
}

namespace {
// A recording with a TaskParameters and a TaskOutcome sample. StoredContract::none is how the
// recorder made them before recordings stored their contract (the main branch before
// TaskParameters carried FD): the same file format, no "contract.<Topic>" meta. The bytes are
// today's (for `none` they are never decoded: the refusal comes first).
enum class StoredContract { none, this_builds };
std::string recording_of(const std::string& file, StoredContract contract) {
  recording::Writer w(file);
  std::vector<recording::Sample> batch;
  for (const std::string topic : {"TaskParameters", "TaskOutcome"}) {
    const auto* type = dds::find_topic_type(topic);
    w.add_topic(topic, type->descriptor->m_typename, std::string(dds::to_string(type->profile)));
    if (contract == StoredContract::this_builds) {
      w.set_meta(std::string(dds::kContractMetaPrefix) + topic, dds::contract_text(*type));
    }
    dds::ErasedSample sample(*type);
    type->from_json(nlohmann::json{{"task_id", 5}}, sample.get());
    batch.push_back({topic, 1, 2, "old-writer", 1, dds::serialize_sample(*type, sample.get())});
  }
  w.append(batch);
  w.set_meta("stopped_wall_ns", "3");
  return file;
}
}  // namespace

TEST_F(Recorder, PlayRefusesARecordingOfTheOlderContractNamingWhatIsMissing) {
  DomainLease domain;
  const auto file = recording_of(temp_file("old-contract-play"), StoredContract::none);
  std::string err;
  const auto st = run_to_end(bin_path("recorder"), {"play", file}, domain.id(), 20s, nullptr, &err);
  EXPECT_EQ(st.code, 1);
  EXPECT_THAT(err, ::testing::HasSubstr("older contract"));
  EXPECT_THAT(err, ::testing::HasSubstr("TaskParameters"));
  EXPECT_THAT(err, ::testing::HasSubstr("first_fruitlet_distance_cm"));
}

TEST_F(Recorder, ExportRefusesARecordingOfTheOlderContractNamingWhatIsMissing) {
  DomainLease domain;
  const auto file = recording_of(temp_file("old-contract-export"), StoredContract::none);
  const auto out = std::filesystem::path(file + "-export");
  std::string err;
  const auto st = run_to_end(bin_path("recorder"), {"export", file, "--out", out.string()},
                             domain.id(), 20s, nullptr, &err);
  EXPECT_EQ(st.code, 1);
  EXPECT_THAT(
      err, ::testing::HasSubstr("first_fruitlet_distance_cm, bundling_point_px, box_corners_px"));
  EXPECT_FALSE(std::filesystem::exists(out / "TaskParameters.jsonl"));
}

TEST_F(Recorder, TheReportRefusesARecordingOfTheOlderContractNamingWhatIsMissing) {
  const auto file = recording_of(temp_file("old-contract-report"), StoredContract::none);
  const auto out = std::filesystem::path(file + "-report");
  std::string err;
  const auto st =
      run_to_end(bin_path("datethin-report"), {file, "--out", out.string(), "--no-plots"},
                 std::nullopt, 30s, nullptr, &err);
  EXPECT_EQ(st.code, 1);
  EXPECT_THAT(err, ::testing::HasSubstr("TaskParameters is of the older contract"));
  EXPECT_THAT(err, ::testing::HasSubstr("first_fruitlet_distance_cm"));
}

TEST_F(Recorder, ExportReadsARecordingThatStoresThisBuildsContract) {
  DomainLease domain;
  const auto file = recording_of(temp_file("this-contract-export"), StoredContract::this_builds);
  const auto out = std::filesystem::path(file + "-export");
  std::string err;
  const auto st = run_to_end(bin_path("recorder"), {"export", file, "--out", out.string()},
                             domain.id(), 20s, nullptr, &err);
  EXPECT_EQ(st.code, 0) << err;
  std::ifstream lines(out / "TaskParameters.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(lines, line)) << err;
  EXPECT_THAT(line, ::testing::HasSubstr("\"first_fruitlet_distance_cm\""));
}
