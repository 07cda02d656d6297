// Recording files that are not what they claim: each gives a RecordingError naming the file and
// the problem, never a crash and never a silently short read.
#include "datethin/recording/recording.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using datethin::recording::Reader;
using datethin::recording::RecordingError;
using datethin::recording::Sample;
using datethin::recording::Writer;

namespace {

fs::path temp_path(const std::string& name) {
  const fs::path dir = fs::path(DATETHIN_TEST_TMP) / "recording_bad_files";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(p.string() + suffix);
  return p;
}

/// A closed recording of `samples` samples of 1 KiB on one topic.
fs::path write_recording(const std::string& name, int samples) {
  const fs::path p = temp_path(name);
  Writer w(p.string());
  w.add_topic("SonarReading", "datethin::SonarReading", "sensor");
  std::vector<Sample> batch;
  for (int i = 0; i < samples; ++i) {
    batch.push_back({"SonarReading", i, 1000 + i, "w", static_cast<std::uint64_t>(i),
                     std::vector<std::uint8_t>(1024, 7)});
  }
  w.append(batch);
  return p;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

void run_sql(const fs::path& p, const char* sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

/// Opens `p` and reads everything; the RecordingError's message, or "" when all of it read.
std::string read_error(const fs::path& p) {
  try {
    const Reader r(p.string());
    (void)r.topics();
    r.for_each({}, 0, [](const Sample&) { return true; });
  } catch (const RecordingError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const fs::path& p, const std::string& words) {
  const std::string m = read_error(p);
  EXPECT_THAT(m, testing::HasSubstr(p.string())) << "message does not name the file: " << m;
  EXPECT_THAT(m, testing::HasSubstr(words)) << "expected '" << words << "' in: " << m;
}

}  // namespace

TEST(RecordingBadFiles, AGoodRecordingReadsCompletely) {
  const fs::path p = write_recording("good.sqlite", 50);
  EXPECT_EQ(read_error(p), "");
  const Reader r(p.string());
  int n = 0;
  r.for_each({}, 0, [&](const Sample& s) { return ++n, s.bytes.size() == 1024; });
  EXPECT_EQ(n, 50);
}

TEST(RecordingBadFiles, MissingFileAndDirectory) {
  expect_error(temp_path("absent.sqlite"), "no such file");
  const fs::path dir = temp_path("a_directory.sqlite");
  fs::create_directories(dir);
  expect_error(dir, "cannot open");
}

TEST(RecordingBadFiles, TextFileIsNotADatabase) {
  const fs::path p = temp_path("text.sqlite");
  write_text(p, "t,x,y,z\n0,0,0,0\n");
  expect_error(p, "not a database");
}

TEST(RecordingBadFiles, EmptyFileIsNotARecording) {
  const fs::path p = temp_path("empty.sqlite");
  write_text(p, "");
  expect_error(p, "not a recording");
}

TEST(RecordingBadFiles, OtherSqliteDatabaseIsNotARecording) {
  const fs::path p = temp_path("other.sqlite");
  run_sql(p,
          "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT); INSERT INTO meta "
          "VALUES('producer','x');");
  expect_error(p, "no format_version: not a recording");
}

TEST(RecordingBadFiles, WrongFormatVersionIsNamed) {
  const fs::path p = write_recording("version2.sqlite", 3);
  run_sql(p, "UPDATE meta SET value = '2' WHERE key = 'format_version';");
  expect_error(p, "format version 2, this build reads 1");
}

TEST(RecordingBadFiles, MissingTableIsNamed) {
  const fs::path p = write_recording("no_samples_table.sqlite", 3);
  run_sql(p, "DROP TABLE samples;");
  expect_error(p, "no such table: samples");
}

TEST(RecordingBadFiles, TruncatedFileIsAnErrorNotAShortRead) {
  const fs::path p = write_recording("truncated.sqlite", 200);
  const auto size = fs::file_size(p);
  ASSERT_GT(size, 100'000u);
  fs::resize_file(p, size / 2);
  expect_error(p, "truncated or corrupt");
}

TEST(RecordingBadFiles, CorruptPagesAreAnError) {
  const fs::path p = write_recording("corrupt.sqlite", 200);
  {
    // A whole page in the middle of the file, from its start: its header is garbage too.
    std::fstream f(p, std::ios::binary | std::ios::in | std::ios::out);
    unsigned char size_field[2] = {};
    f.seekg(16);  // the page size, big-endian, in SQLite's file header
    f.read(reinterpret_cast<char*>(size_field), 2);
    const std::uintmax_t field = (std::uintmax_t{size_field[0]} << 8U) | size_field[1];
    const std::uintmax_t page = field == 1 ? 65536 : field;  // 1 stands for 65536
    ASSERT_GE(page, 512u);
    const std::uintmax_t pages = fs::file_size(p) / page;
    ASSERT_GE(pages, 3u);
    f.seekp(static_cast<std::streamoff>(pages / 2 * page));
    const std::string garbage(page, '\xA5');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  expect_error(p, "corrupt");
}

TEST(RecordingBadFiles, HugeStartOffsetDoesNotOverflow) {
  const fs::path p = write_recording("offset.sqlite", 3);
  const Reader r(p.string());
  int n = 0;
  r.for_each({}, std::numeric_limits<std::int64_t>::max(),
             [&](const Sample&) { return ++n, true; });
  EXPECT_EQ(n, 0);
  r.for_each({}, std::numeric_limits<std::int64_t>::min(),
             [&](const Sample&) { return ++n, true; });
  EXPECT_EQ(n, 3);
}

TEST(RecordingWriters, EachTopicListsItsDistinctWritersSorted) {
  const fs::path p = temp_path("writers.sqlite");
  {
    Writer w(p.string());
    w.add_topic("SonarReading", "datethin::SonarReading", "sensor");
    w.add_topic("CameraFrame", "datethin::CameraFrame", "sensor");
    w.append({{"SonarReading", 1, 1, "sonar-b", 1, {}},
              {"SonarReading", 2, 2, "sonar-a", 1, {}},
              {"SonarReading", 3, 3, "sonar-b", 2, {}},
              {"CameraFrame", 4, 4, "camera", 1, {}}});
  }
  const auto writers = Reader(p.string()).writers();
  EXPECT_EQ(writers.at("SonarReading"), (std::vector<std::string>{"sonar-a", "sonar-b"}));
  EXPECT_EQ(writers.at("CameraFrame"), (std::vector<std::string>{"camera"}));
}
