#include "datethin/mcap/reader.hpp"
#include "datethin/mcap/writer.hpp"
#include "datethin/test_support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace mcap = datethin::mcap;
using datethin::test_support::TempDirTest;

namespace {

// Message i of a test file: channel 1 or 2, bytes that say which message it is.
std::vector<std::uint8_t> payload(int i) {
  std::vector<std::uint8_t> bytes(16 + static_cast<std::size_t>(i % 7) * 100);
  for (std::size_t k = 0; k < bytes.size(); ++k) bytes[k] = static_cast<std::uint8_t>(i + k);
  return bytes;
}

struct Written {
  std::uint16_t schema = 0, camera = 0, sonar = 0;
};

Written write_file(const std::filesystem::path& path, mcap::Compression compression, int messages,
                   bool close = true) {
  mcap::WriterOptions options;
  options.compression = compression;
  options.chunk_size_bytes = 4096;
  mcap::Writer w(path, options);
  Written ids;
  ids.schema = w.add_schema("datethin::CameraFrame", "omgidl", "module datethin { };");
  ids.camera = w.add_channel(ids.schema, "CameraFrame", "cdr", {{"qos", "reliable"}});
  ids.sonar = w.add_channel(ids.schema, "SonarReading", "cdr", {});
  for (int i = 0; i < messages; ++i) {
    const auto bytes = payload(i);
    w.write({.channel_id = i % 3 == 0 ? ids.sonar : ids.camera,
             .sequence = static_cast<std::uint32_t>(i),
             .log_time_ns = 1000U + static_cast<std::uint64_t>(i),
             .publish_time_ns = 500U + static_cast<std::uint64_t>(i),
             .data = bytes});
  }
  if (close) w.close();
  return ids;
}

std::vector<std::uint8_t> file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

class McapRoundTrip : public testing::TestWithParam<mcap::Compression> {
 protected:
  void TearDown() override { dir_.keep_if_failed(); }
  datethin::test_support::TempDir dir_;
};

TEST_P(McapRoundTrip, EveryMessageReadsBackInOrderWithItsBytesAndTimes) {
  const auto path = dir_ / "run.mcap";
  write_file(path, GetParam(), 100);
  int i = 0;
  const mcap::Scan scan =
      mcap::Reader(path).scan([&](const mcap::Channel& c, const mcap::Message& m) {
        EXPECT_EQ(c.topic, i % 3 == 0 ? "SonarReading" : "CameraFrame");
        EXPECT_EQ(m.sequence, static_cast<std::uint32_t>(i));
        EXPECT_EQ(m.log_time_ns, 1000U + static_cast<std::uint64_t>(i));
        EXPECT_EQ(m.publish_time_ns, 500U + static_cast<std::uint64_t>(i));
        const auto want = payload(i);
        EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), want.begin(), want.end())) << i;
        ++i;
        return true;
      });
  EXPECT_EQ(i, 100);
  EXPECT_TRUE(scan.complete);
  EXPECT_GT(scan.chunks, 1U) << "4 KiB chunks hold a few messages each";
}

TEST_P(McapRoundTrip, TheSummaryCountsWhatWasWrittenWithoutAScan) {
  const auto path = dir_ / "run.mcap";
  const Written ids = write_file(path, GetParam(), 100);
  const auto summary = mcap::Reader(path).summary();
  ASSERT_TRUE(summary.has_value());
  ASSERT_TRUE(summary->statistics.has_value());
  const mcap::Statistics& s = *summary->statistics;
  EXPECT_EQ(s.message_count, 100U);
  EXPECT_EQ(s.schema_count, 1U);
  EXPECT_EQ(s.channel_count, 2U);
  EXPECT_EQ(s.message_start_time_ns, 1000U);
  EXPECT_EQ(s.message_end_time_ns, 1099U);
  EXPECT_EQ(s.channel_message_counts.at(ids.sonar), 34U);
  EXPECT_EQ(s.channel_message_counts.at(ids.camera), 66U);
  EXPECT_EQ(s.chunk_count, summary->chunk_indexes.size());
  ASSERT_EQ(summary->channels.size(), 2U);
  EXPECT_EQ(summary->channels[0].metadata.at("qos"), "reliable");
  ASSERT_EQ(summary->schemas.size(), 1U);
  EXPECT_EQ(summary->schemas[0].name, "datethin::CameraFrame");
  for (const mcap::ChunkIndex& c : summary->chunk_indexes) {
    EXPECT_EQ(c.compression, GetParam());
    EXPECT_LE(c.message_start_time_ns, c.message_end_time_ns);
    EXPECT_GT(c.message_index_length, 0U);
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         testing::Values(mcap::Compression::none, mcap::Compression::zstd,
                                         mcap::Compression::lz4));

class McapFile : public TempDirTest {};

TEST_F(McapFile, AFileCutShortReadsUpToItsLastWholeChunk) {
  const auto path = temp_dir_ / "cut.mcap";
  write_file(path, mcap::Compression::zstd, 100);
  auto bytes = file_bytes(path);
  const auto summary = mcap::Reader(path).summary();
  ASSERT_TRUE(summary.has_value());
  const mcap::ChunkIndex& third = summary->chunk_indexes.at(2);
  // Cut in the middle of the third chunk: the first two chunks' messages survive.
  bytes.resize(third.chunk_start_offset + third.chunk_length / 2);
  write_bytes(path, bytes);
  std::uint64_t seen = 0;
  const mcap::Reader cut(path);
  EXPECT_FALSE(cut.summary().has_value());
  const mcap::Scan scan = cut.scan([&](const auto&, const auto&) { return ++seen, true; });
  EXPECT_FALSE(scan.complete);
  EXPECT_EQ(scan.chunks, 2U);
  EXPECT_GT(seen, 0U);
  EXPECT_LT(seen, 100U);
  EXPECT_EQ(scan.good_bytes, third.chunk_start_offset + 0U);
}

TEST_F(McapFile, AWriterDroppedWithoutCloseStillFinishesTheFile) {
  const auto path = temp_dir_ / "dropped.mcap";
  write_file(path, mcap::Compression::lz4, 10, /*close=*/false);
  const auto summary = mcap::Reader(path).summary();
  ASSERT_TRUE(summary.has_value());
  EXPECT_EQ(summary->statistics->message_count, 10U);
}

TEST_F(McapFile, AFileWithoutTheMagicIsRefusedNamingIt) {
  const auto path = temp_dir_ / "not.mcap";
  std::ofstream(path) << "SQLite format 3";
  try {
    (void)mcap::Reader(path);
    FAIL() << "read a file without the MCAP magic";
  } catch (const mcap::FormatError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("not.mcap"));
    EXPECT_THAT(e.what(), testing::HasSubstr("not an MCAP file"));
  }
}

TEST_F(McapFile, AChunkWhoseBytesChangedFailsItsCrc) {
  const auto path = temp_dir_ / "bad.mcap";
  write_file(path, mcap::Compression::none, 20);
  const auto first = mcap::Reader(path).summary()->chunk_indexes.at(0);
  auto bytes = file_bytes(path);
  bytes.at(first.chunk_start_offset + first.chunk_length - 1) ^= 0xFF;  // the last record byte
  write_bytes(path, bytes);
  EXPECT_THROW((void)mcap::Reader(path).scan([](const auto&, const auto&) { return true; }),
               mcap::FormatError);
}

TEST_F(McapFile, MessageIndexesPointAtTheirMessagesInsideTheChunk) {
  const auto path = temp_dir_ / "indexed.mcap";
  write_file(path, mcap::Compression::none, 30);
  const auto summary = mcap::Reader(path).summary();
  ASSERT_TRUE(summary.has_value());
  const auto bytes = file_bytes(path);
  std::uint64_t indexed = 0;
  for (const mcap::ChunkIndex& c : summary->chunk_indexes) {
    for (const auto& [channel, offset] : c.message_index_offsets) {
      ASSERT_EQ(bytes.at(offset), 0x07) << "a MessageIndex record at " << offset;
      std::uint32_t list = 0;
      std::memcpy(&list, bytes.data() + offset + 9 + 2, 4);
      indexed += list / 16;
    }
    // The chunk's records start after its fixed fields; the first index entry is a Message.
    const std::size_t records = c.chunk_start_offset + 9 + 8 + 8 + 8 + 4 + 4 + 8;
    EXPECT_EQ(bytes.at(records), 0x05);
  }
  EXPECT_EQ(indexed, 30U);
}

TEST_F(McapFile, MetadataIsWrittenCountedAndReadBack) {
  const auto path = temp_dir_ / "meta.mcap";
  {
    mcap::Writer w(path, {});
    w.write_metadata({"datethin.topic_stats", {{"CameraFrame", "{\"dropped\":0}"}}});
    w.close();
  }
  const mcap::Reader r(path);
  EXPECT_EQ(r.summary()->statistics->metadata_count, 1U);
  const mcap::Scan scan = r.scan([](const auto&, const auto&) { return true; });
  ASSERT_EQ(scan.metadata.size(), 1U);
  EXPECT_EQ(scan.metadata[0].name, "datethin.topic_stats");
  EXPECT_EQ(scan.metadata[0].entries.at("CameraFrame"), "{\"dropped\":0}");
  EXPECT_TRUE(scan.complete);
}

TEST_F(McapFile, AScanListsEachSchemaAndChannelOnceThoughTheSummaryRepeatsThem) {
  const auto path = temp_dir_ / "once.mcap";
  write_file(path, mcap::Compression::zstd, 10);
  const mcap::Scan scan = mcap::Reader(path).scan([](const auto&, const auto&) { return true; });
  EXPECT_EQ(scan.schemas.size(), 1U);
  EXPECT_EQ(scan.channels.size(), 2U);
}
