// `recorder export --format mcap` read by third-party code: the MCAP project's indexed reader
// (@mcap/core) and Foxglove's IDL decoder (@foxglove/omgidl-*), through tests/node/read_mcap.mjs.
// Every message decodes with the schema the file carries; counts and channels agree with the
// recording.
#include "datethin/dds/contract.hpp"
#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/recording/mcap_recording.hpp"
#include "datethin/recording/recording.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <thread>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

constexpr int kPerTopic = 4;

// A camera's frame i (2 x 1 pixels, bgr8) and the task perception made of it, so the export has a
// frame to show and annotations to draw on it.
nlohmann::json camera_fields(const std::string& topic, int i) {
  if (topic == "CameraFrame") {
    return {{"camera_id", "cam-test"},
            {"frame_sequence", i + 1},
            {"width_px", 2},
            {"height_px", 1},
            {"pixels", "AAECAwQF"},
            {"intrinsics", {{"fx_px", 1000.0}, {"fy_px", 1000.0}, {"cx_px", 1.0}, {"cy_px", 0.5}}},
            {"camera_pose", {{"orientation", {{"w", 1.0}}}}}};
  }
  if (topic == "TaskParameters")
    return {{"camera_id", "cam-test"}, {"frame_sequence", i + 1}, {"task_id", 100 + i}};
  if (topic == "MetaParameters")
    return {{"task_id", 100 + i}, {"kind", "TASK_THINNING"}, {"goal_m", {{"z", 2.0}}}};
  return nlohmann::json::object();
}

// A recording of kPerTopic samples of every topic, as the recorder stores them.
void write_recording(const fs::path& file) {
  recording::Writer w(file.string());
  std::vector<recording::Sample> batch;
  for (const dds::TopicTypeInfo& type : dds::topic_types()) {
    const std::string topic(type.name);
    w.add_topic(topic, type.descriptor->m_typename, std::string(dds::to_string(type.profile)));
    w.set_meta(std::string(dds::kContractMetaPrefix) + topic, dds::contract_text(type));
    for (int i = 0; i < kPerTopic; ++i) {
      dds::ErasedSample sample(type);
      // Header values past 2^53, so a reader that rounds 64-bit integers would show it.
      nlohmann::json j{{"header",
                        {{"sequence_number", i + 1},
                         {"source_time_ns", 1798171733693569304LL + i},
                         {"wall_time_ns", 1798171728429826133LL + i}}}};
      j.update(camera_fields(topic, i));
      type.from_json(j, sample.get());
      batch.push_back({topic, 1000 + i, 2000 + i, topic + "-writer",
                       static_cast<std::uint64_t>(i + 1),
                       dds::serialize_sample(type, sample.get())});
    }
  }
  w.append(batch);
  w.set_meta("stopped_wall_ns", "3000");
}

// `recorder export FILE --out OUT` (JSON lines; it reads either format); OUT.
fs::path jsonl_export(const fs::path& file, const fs::path& out) {
  std::string err;
  const ExitStatus st =
      run_to_end(bin_path("recorder"), {"export", file.string(), "--out", out.string()},
                 std::nullopt, 60s, nullptr, &err);
  EXPECT_EQ(st.code, 0) << err;
  return out;
}

// tests/node/read_mcap.mjs on `file`; its JSON report, or the reason it failed.
nlohmann::json third_party_report(const fs::path& file,
                                  const std::vector<std::string>& flags = {}) {
  const std::string script = source_path("tests/node/read_mcap.mjs");
  if (!fs::exists(source_path("tests/node/node_modules/@mcap/core"))) {
    ADD_FAILURE() << "tests/node has no node_modules: run deploy/install-deps.sh (npm ci)";
    return {};
  }
  const auto node = find_on_path("node");
  if (!node) {
    ADD_FAILURE() << "no node on PATH: the MCAP reader tests need Node 20";
    return {};
  }
  std::vector<std::string> args{script, file.string()};
  args.insert(args.end(), flags.begin(), flags.end());
  std::string out, err;
  const ExitStatus st = run_to_end(*node, args, std::nullopt, 60s, &out, &err);
  if (!st.exited || st.code != 0) {
    ADD_FAILURE() << "read_mcap.mjs exited " << st.code << ": " << err;
    return {};
  }
  return nlohmann::json::parse(out);
}

class McapExport : public test_support::TempDirTest {
 protected:
  // The JSON-lines export of the test recording; its folder.
  fs::path exported_jsonl() {
    const fs::path db = temp_dir_ / "run.db";
    if (!fs::exists(db)) write_recording(db);
    return jsonl_export(db, temp_dir_ / "jsonl");
  }
  // Exports the test recording with `compression`; the MCAP file's path.
  fs::path exported(const std::string& compression) {
    const fs::path db = temp_dir_ / "run.db";
    if (!fs::exists(db)) write_recording(db);
    const fs::path out = temp_dir_ / ("run-" + compression + ".mcap");
    std::string err;
    const ExitStatus st = run_to_end(bin_path("recorder"),
                                     {"export", db.string(), "--format", "mcap", "--compression",
                                      compression, "--out", out.string()},
                                     std::nullopt, 60s, nullptr, &err);
    EXPECT_EQ(st.code, 0) << err;
    return out;
  }
};

}  // namespace

TEST_F(McapExport, EveryMessageDecodesInTheThirdPartyIndexedReader) {
  for (const std::string compression : {"zstd", "lz4", "none"}) {
    const nlohmann::json report = third_party_report(exported(compression));
    ASSERT_TRUE(report.is_object()) << compression;
    const std::size_t topics = dds::topic_types().size();
    // The topics' cdr channels, and the camera's image and annotations channels (JSON).
    EXPECT_EQ(report["statistics"]["message_count"],
              std::to_string(topics * kPerTopic + 3 * kPerTopic));
    EXPECT_EQ(report["statistics"]["channel_count"], topics + 2);
    for (const dds::TopicTypeInfo& type : dds::topic_types()) {
      const nlohmann::json& t = report["topics"][std::string(type.name)];
      EXPECT_EQ(t["count"], kPerTopic) << type.name << " (" << compression << ")";
      EXPECT_EQ(t["decoded"], kPerTopic) << type.name << " (" << compression << ")";
      EXPECT_EQ(t["first_sequence"], 1) << type.name;
      EXPECT_EQ(t["last_log_time_ns"], std::to_string(2000 + kPerTopic - 1)) << type.name;
    }
  }
}

TEST_F(McapExport, EveryMessageEqualsTheJsonLinesExportFieldByField) {
  const fs::path mcap = exported("zstd");
  const nlohmann::json report = third_party_report(mcap, {"--against", exported_jsonl().string()});
  ASSERT_TRUE(report.is_object());
  ASSERT_EQ(report["compared"].size(), dds::topic_types().size());
  for (const auto& [topic, c] : report["compared"].items()) {
    EXPECT_EQ(c["compared"], kPerTopic) << topic;
    EXPECT_EQ(c["mismatches"], 0) << topic << ": " << c["first_mismatch"].dump();
  }
}

TEST_F(McapExport, EachChannelNamesItsSchemaQosProfileAndWriters) {
  const nlohmann::json report = third_party_report(exported("zstd"));
  ASSERT_TRUE(report.is_object());
  ASSERT_EQ(report["channels"].size(), dds::topic_types().size() + 2);
  for (const nlohmann::json& c : report["channels"]) {
    if (c["message_encoding"] == "json") continue;  // the camera's channels (next test)
    const auto* type = dds::find_topic_type(c["topic"].get<std::string>());
    ASSERT_NE(type, nullptr) << c.dump();
    EXPECT_EQ(c["message_encoding"], "cdr");
    EXPECT_EQ(c["schema"], type->descriptor->m_typename);
    EXPECT_EQ(c["metadata"]["qos_profile"], dds::to_string(type->profile));
    EXPECT_EQ(c["metadata"]["writers"],
              nlohmann::json::array({c["topic"].get<std::string>() + "-writer"}).dump());
  }
}

TEST_F(McapExport, FramesAreFoxgloveImagesWithTheBoxBundlingAndCutPointsOnTheirCamera) {
  const nlohmann::json report = third_party_report(exported("zstd"));
  ASSERT_TRUE(report.is_object());
  std::map<std::string, std::string> schema_of;
  for (const nlohmann::json& c : report["channels"])
    schema_of[c["topic"].get<std::string>()] = c["schema"].get<std::string>();
  EXPECT_EQ(schema_of["/camera/cam-test/image"], "foxglove.RawImage");
  EXPECT_EQ(schema_of["/camera/cam-test/annotations"], "foxglove.ImageAnnotations");
  // Decoded means every property of the channel's JSON schema is in the message.
  EXPECT_EQ(report["topics"]["/camera/cam-test/image"]["decoded"], kPerTopic);
  // One set when the task's parameters come, and again with the cut point when its meta do.
  EXPECT_EQ(report["topics"]["/camera/cam-test/annotations"]["decoded"], 2 * kPerTopic);
}

TEST_F(McapExport, AFileCutShortReadsInTheThirdPartyStreamReaderUpToItsLastChunk) {
  const fs::path whole = exported("zstd");
  const fs::path cut = temp_dir_ / "cut.mcap";
  fs::copy_file(whole, cut);
  fs::resize_file(cut, fs::file_size(whole) - 200);  // the summary and footer gone
  const nlohmann::json report = third_party_report(cut, {"--stream"});
  ASSERT_TRUE(report.is_object());
  EXPECT_FALSE(report["complete"]);
  std::size_t messages = 0;
  for (const auto& [topic, t] : report["topics"].items()) messages += t["count"].get<std::size_t>();
  EXPECT_EQ(messages, dds::topic_types().size() * kPerTopic + 3 * kPerTopic)
      << "every chunk lies before the summary";
}

// `recorder record --format mcap`: the recorder writing MCAP as it records.
class McapRecord : public test_support::TempDirTest {
 protected:
  // Records 200 TaskCancel samples into an MCAP file; stops with SIGINT or SIGKILL.
  fs::path record(bool kill) {
    DomainLease domain;
    const fs::path file = temp_dir_ / "live.mcap";
    const dds::Participant participant(domain.id());
    dds::Writer<datethin_TaskCancel> writer(participant);
    Process rec(bin_path("recorder"),
                {"record", "--format", "mcap", "--out", file.string(), "--topics", "TaskCancel"},
                domain.id());
    EXPECT_TRUE(writer.wait_for_matched(1, 20s)) << rec.stderr_text();
    dds::Owned<datethin_TaskCancel> cancel;
    for (int i = 0; i < 200; ++i) {
      cancel->task_id = static_cast<std::uint64_t>(i + 1);
      cancel->header.sequence_number = static_cast<std::uint64_t>(i + 1);
      writer.write(*cancel);
      std::this_thread::sleep_for(2ms);
    }
    std::this_thread::sleep_for(400ms);  // a few batch periods: the batches are chunks on disk
    if (kill) {
      rec.kill9();
    } else {
      const ExitStatus st = rec.stop();
      EXPECT_EQ(st.code, 0) << rec.stderr_text();
    }
    return file;
  }
  // The recorder's own JSON-lines export of `file` (it reads MCAP too); its folder.
  fs::path exported_jsonl(const fs::path& file) { return jsonl_export(file, temp_dir_ / "jsonl"); }
  std::string info(const fs::path& file) {
    std::string out, err;
    const ExitStatus st =
        run_to_end(bin_path("recorder"), {"info", file.string()}, std::nullopt, 20s, &out, &err);
    EXPECT_EQ(st.code, 0) << err;
    return out;
  }
};

TEST_F(McapRecord, ACleanStopGivesAFileTheThirdPartyIndexedReaderOpens) {
  const fs::path file = record(false);
  const nlohmann::json report =
      third_party_report(file, {"--against", exported_jsonl(file).string()});
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["topics"]["TaskCancel"]["count"], 200);
  EXPECT_EQ(report["topics"]["TaskCancel"]["decoded"], 200);
  EXPECT_EQ(report["statistics"]["message_count"], "200");
  EXPECT_EQ(report["compared"]["TaskCancel"]["compared"], 200);
  EXPECT_EQ(report["compared"]["TaskCancel"]["mismatches"], 0)
      << report["compared"]["TaskCancel"]["first_mismatch"].dump();
  const std::string out = info(file);
  EXPECT_THAT(out, testing::HasSubstr("format:   mcap"));
  EXPECT_THAT(out, testing::HasSubstr("complete: yes"));
  EXPECT_THAT(out, testing::HasSubstr("contract: this build's"));
}

TEST_F(McapRecord, AfterKillNineEveryFinishedBatchReadsAndInfoSaysIncomplete) {
  const fs::path file = record(true);
  const std::string out = info(file);
  EXPECT_THAT(out, testing::HasSubstr("complete: no"));
  EXPECT_THAT(out, testing::HasSubstr("TaskCancel"));
  std::uint64_t count = 0;
  for (const auto& t : recording::McapReader(file.string()).topics())
    if (t.name == "TaskCancel") count = t.count;
  // At most the batch in flight (about 100 ms) may be lost; all 200 were sent 400 ms before.
  EXPECT_GT(count, 150U);
  EXPECT_LE(count, 200U);
  const nlohmann::json report =
      third_party_report(file, {"--stream", "--against", exported_jsonl(file).string()});
  ASSERT_TRUE(report.is_object());
  EXPECT_FALSE(report["complete"]);
  EXPECT_EQ(report["topics"]["TaskCancel"]["count"], count) << "the MCAP reader reads as far";
  EXPECT_EQ(report["compared"]["TaskCancel"]["compared"], count);
  EXPECT_EQ(report["compared"]["TaskCancel"]["mismatches"], 0)
      << report["compared"]["TaskCancel"]["first_mismatch"].dump();
}
