// `recorder export --format mcap` read by third-party code: the MCAP project's indexed reader
// (@mcap/core) and Foxglove's IDL decoder (@foxglove/omgidl-*), through tests/node/read_mcap.mjs.
// Every message decodes with the schema the file carries; counts and channels agree with the
// recording.
#include "datethin/dds/contract.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/recording/recording.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <string>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

constexpr int kPerTopic = 4;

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
      type.from_json(nlohmann::json{{"header",
                                     {{"sequence_number", i + 1},
                                      {"source_time_ns", 1798171733693569304LL + i},
                                      {"wall_time_ns", 1798171728429826133LL + i}}}},
                     sample.get());
      batch.push_back({topic, 1000 + i, 2000 + i, topic + "-writer",
                       static_cast<std::uint64_t>(i + 1),
                       dds::serialize_sample(type, sample.get())});
    }
  }
  w.append(batch);
  w.set_meta("stopped_wall_ns", "3000");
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
    const fs::path out = temp_dir_ / "jsonl";
    std::string err;
    const ExitStatus st =
        run_to_end(bin_path("recorder"), {"export", db.string(), "--out", out.string()},
                   std::nullopt, 60s, nullptr, &err);
    EXPECT_EQ(st.code, 0) << err;
    return out;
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
    EXPECT_EQ(report["statistics"]["message_count"], std::to_string(topics * kPerTopic));
    EXPECT_EQ(report["statistics"]["channel_count"], topics);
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
  ASSERT_EQ(report["channels"].size(), dds::topic_types().size());
  for (const nlohmann::json& c : report["channels"]) {
    const auto* type = dds::find_topic_type(c["topic"].get<std::string>());
    ASSERT_NE(type, nullptr) << c.dump();
    EXPECT_EQ(c["message_encoding"], "cdr");
    EXPECT_EQ(c["schema"], type->descriptor->m_typename);
    EXPECT_EQ(c["metadata"]["qos_profile"], dds::to_string(type->profile));
    EXPECT_EQ(c["metadata"]["writers"],
              nlohmann::json::array({c["topic"].get<std::string>() + "-writer"}).dump());
  }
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
  EXPECT_EQ(messages, dds::topic_types().size() * kPerTopic)
      << "every chunk lies before the summary";
}
