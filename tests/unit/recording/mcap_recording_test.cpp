// The MCAP recording against the SQLite one's interface: what is written reads back, and a file
// cut short still opens with every batch before the cut.
#include "datethin/recording/mcap_recording.hpp"
#include "datethin/mcap/reader.hpp"
#include "datethin/test_support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace rec = datethin::recording;
namespace fs = std::filesystem;

namespace {

std::vector<rec::Sample> batch(int first, int n) {
  std::vector<rec::Sample> out;
  for (int i = first; i < first + n; ++i) {
    out.push_back({i % 2 ? "SonarReading" : "CameraFrame", 1000 + i, 5000 + i, "w",
                   static_cast<std::uint64_t>(i),
                   std::vector<std::uint8_t>(100, static_cast<std::uint8_t>(i))});
  }
  return out;
}

void write_three_batches(const fs::path& path, bool close) {
  rec::McapWriter w(path.string(), "module datethin { };");
  w.add_topic("CameraFrame", "datethin::CameraFrame", "sensor");
  w.add_topic("SonarReading", "datethin::SonarReading", "sensor");
  w.set_meta("started_wall_ns", "1");
  for (int b = 0; b < 3; ++b) w.append(batch(10 * b, 10));
  w.set_stats("CameraFrame", {15, 15, 0, 2, 1});
  w.set_meta("stopped_wall_ns", "2");
  if (close) w.close();
}

}  // namespace

class McapRecording : public datethin::test_support::TempDirTest {};

TEST_F(McapRecording, TopicsMetaStatsAndSamplesReadBack) {
  const fs::path path = temp_dir_ / "run.mcap";
  write_three_batches(path, true);
  EXPECT_TRUE(rec::is_mcap(path.string()));
  const rec::McapReader r(path.string());
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(r.meta("started_wall_ns"), "1");
  EXPECT_EQ(r.meta("stopped_wall_ns"), "2");
  EXPECT_FALSE(r.meta("no_such_key").has_value());
  const auto topics = r.topics();
  ASSERT_EQ(topics.size(), 2U);
  EXPECT_EQ(topics[0].name, "CameraFrame");
  EXPECT_EQ(topics[0].type_name, "datethin::CameraFrame");
  EXPECT_EQ(topics[0].qos, "sensor");
  EXPECT_EQ(topics[0].count, 15U);
  EXPECT_EQ(topics[0].bytes, 1500U);
  EXPECT_EQ(topics[0].stats.dds_lost, 2U);
  EXPECT_EQ(topics[0].stats.dds_rejected, 1U);
  int n = 0;
  r.for_each({"SonarReading"}, 0, [&](const rec::Sample& s) {
    EXPECT_EQ(s.topic, "SonarReading");
    EXPECT_EQ(s.receive_time_ns, 5000 + static_cast<std::int64_t>(s.sequence_number));
    EXPECT_EQ(s.source_time_ns, 1000 + static_cast<std::int64_t>(s.sequence_number));
    EXPECT_EQ(s.bytes,
              std::vector<std::uint8_t>(100, static_cast<std::uint8_t>(s.sequence_number)));
    return ++n, true;
  });
  EXPECT_EQ(n, 15);
}

TEST_F(McapRecording, StartOffsetSkipsTheFirstSamples) {
  const fs::path path = temp_dir_ / "run.mcap";
  write_three_batches(path, true);
  int n = 0;
  rec::McapReader(path.string()).for_each({}, 20, [&](const rec::Sample&) { return ++n, true; });
  EXPECT_EQ(n, 10);
}

TEST_F(McapRecording, AFileCutInItsLastBatchKeepsTheBatchesBefore) {
  const fs::path path = temp_dir_ / "cut.mcap";
  write_three_batches(path, true);
  // Cut in the middle of the third batch's chunk.
  const auto summary = datethin::mcap::Reader(path).summary();
  ASSERT_TRUE(summary.has_value());
  const auto& third = summary->chunk_indexes.at(2);
  const std::uint64_t keep = third.chunk_start_offset + third.chunk_length / 2;
  fs::resize_file(path, keep);
  const rec::McapReader r(path.string());
  EXPECT_FALSE(r.complete());
  EXPECT_EQ(r.meta("started_wall_ns"), "1");
  std::uint64_t samples = 0;
  for (const auto& t : r.topics()) samples += t.count;
  EXPECT_EQ(samples, 20U) << "the first two batches, whole";
}

TEST_F(McapRecording, TheMagicAloneOpensAsAnEmptyIncompleteRecording) {
  const fs::path path = temp_dir_ / "x.mcap";
  std::ofstream(path) << "\x89MCAP0\r\n";  // the magic and nothing else
  EXPECT_TRUE(rec::is_mcap(path.string()));
  std::ofstream(temp_dir_ / "y.db") << "SQLite format 3";
  EXPECT_FALSE(rec::is_mcap((temp_dir_ / "y.db").string()));
  const rec::McapReader r(path.string());
  EXPECT_FALSE(r.complete());
  EXPECT_TRUE(r.topics().empty());
}
