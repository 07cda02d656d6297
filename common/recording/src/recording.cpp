#include "datethin/recording/recording.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <optional>

namespace datethin::recording {
namespace {

void exec(sqlite3* db, const std::string& sql, const std::string& path) {
  char* error = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : "unknown error";
    sqlite3_free(error);
    throw RecordingError("recording " + path + ": " + message + " (in: " + sql.substr(0, 60) + ")");
  }
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) throw error();
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() const { return stmt_; }
  // True for a row, false when done; a damaged file (truncated, corrupt pages) throws instead of
  // looking like the end of the data.
  bool step() const {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw error();
  }
  // The error of the last call, naming the file; a damaged file says so.
  RecordingError error() const {
    const bool damaged = sqlite3_errcode(db_) == SQLITE_CORRUPT;
    return RecordingError("recording " + path_ + ": " + sqlite3_errmsg(db_) +
                          (damaged ? " (truncated or corrupt file?)" : ""));
  }

 private:
  sqlite3* db_;
  const std::string& path_;
  sqlite3_stmt* stmt_ = nullptr;
};

std::string text(sqlite3_stmt* s, int col) {
  const auto* t = sqlite3_column_text(s, col);
  return t ? reinterpret_cast<const char*>(t) : "";
}

}  // namespace

Writer::Writer(const std::string& path) : path_(path) {
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
  std::filesystem::remove(path + "-journal");
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw RecordingError("recording " + path + ": cannot create: " + message);
  }
  // Frames are appended, never rewritten: with a rollback journal a batch's pages are written once
  // (the journal holds only the few pages a commit changes; WAL wrote every page twice, once more
  // at its checkpoint) and 64 KiB pages cut a frame's overflow chain sixteenfold. A killed
  // process still leaves every committed batch: the next open rolls back the one in flight.
  exec(db_, "PRAGMA page_size=65536; PRAGMA journal_mode=TRUNCATE; PRAGMA synchronous=NORMAL;",
       path_);
  exec(db_,
       "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
       "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT UNIQUE, type_name TEXT, qos TEXT);"
       "CREATE TABLE samples(id INTEGER PRIMARY KEY, topic_id INTEGER, source_time_ns INTEGER,"
       " receive_time_ns INTEGER, writer TEXT, sequence_number INTEGER, data BLOB);"
       "CREATE TABLE topic_stats(topic_id INTEGER PRIMARY KEY, received INTEGER, written INTEGER,"
       " dropped INTEGER, dds_lost INTEGER, dds_rejected INTEGER);",
       path_);
  set_meta("format_version", std::to_string(kFormatVersion));
  if (sqlite3_prepare_v2(db_,
                         "INSERT INTO samples(topic_id, source_time_ns, receive_time_ns, writer, "
                         "sequence_number, data)"
                         " VALUES(?,?,?,?,?,?)",
                         -1, &insert_, nullptr) != SQLITE_OK) {
    throw RecordingError("recording " + path_ + ": " + sqlite3_errmsg(db_));
  }
}

Writer::~Writer() {
  sqlite3_finalize(insert_);
  sqlite3_close(db_);
}

void Writer::set_meta(const std::string& key, const std::string& value) {
  Statement s(db_, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)", path_);
  sqlite3_bind_text(s.get(), 1, key.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 2, value.c_str(), -1, SQLITE_TRANSIENT);
  (void)s.step();
}

void Writer::add_topic(const std::string& name, const std::string& type_name,
                       const std::string& qos) {
  Statement s(db_, "INSERT INTO topics(name, type_name, qos) VALUES(?, ?, ?)", path_);
  sqlite3_bind_text(s.get(), 1, name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 2, type_name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 3, qos.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(s.get()) != SQLITE_DONE)
    throw RecordingError("recording " + path_ + ": " + sqlite3_errmsg(db_));
  topics_.emplace_back(name, sqlite3_last_insert_rowid(db_));
}

std::int64_t Writer::topic_id(const std::string& name) const {
  for (const auto& [n, id] : topics_) {
    if (n == name) return id;
  }
  throw RecordingError("recording " + path_ + ": topic " + name + " was not added");
}

void Writer::append(const std::vector<Sample>& batch) {
  if (batch.empty()) return;
  exec(db_, "BEGIN", path_);
  for (const auto& s : batch) {
    sqlite3_reset(insert_);
    sqlite3_bind_int64(insert_, 1, topic_id(s.topic));
    sqlite3_bind_int64(insert_, 2, s.source_time_ns);
    sqlite3_bind_int64(insert_, 3, s.receive_time_ns);
    sqlite3_bind_text(insert_, 4, s.writer.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(insert_, 5, static_cast<sqlite3_int64>(s.sequence_number));
    sqlite3_bind_blob64(insert_, 6, s.bytes.data(), s.bytes.size(), SQLITE_STATIC);
    if (sqlite3_step(insert_) != SQLITE_DONE) {
      const std::string message = sqlite3_errmsg(db_);
      exec(db_, "ROLLBACK", path_);
      throw RecordingError("recording " + path_ + ": " + message);
    }
  }
  exec(db_, "COMMIT", path_);
}

void Writer::set_stats(const std::string& topic, const TopicStats& st) {
  Statement s(db_,
              "INSERT OR REPLACE INTO topic_stats(topic_id, received, written, dropped, dds_lost, "
              "dds_rejected)"
              " VALUES(?,?,?,?,?,?)",
              path_);
  sqlite3_bind_int64(s.get(), 1, topic_id(topic));
  sqlite3_bind_int64(s.get(), 2, static_cast<sqlite3_int64>(st.received));
  sqlite3_bind_int64(s.get(), 3, static_cast<sqlite3_int64>(st.written));
  sqlite3_bind_int64(s.get(), 4, static_cast<sqlite3_int64>(st.dropped));
  sqlite3_bind_int64(s.get(), 5, static_cast<sqlite3_int64>(st.dds_lost));
  sqlite3_bind_int64(s.get(), 6, static_cast<sqlite3_int64>(st.dds_rejected));
  (void)s.step();
}

Reader::Reader(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path)) throw RecordingError("recording " + path + ": no such file");
  // Read-write open (not read-only) so SQLite can roll back the batch a killed recorder left in
  // flight (or replay the WAL of a recording made in WAL mode).
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw RecordingError("recording " + path + ": cannot open: " + message);
  }
  try {
    const auto version = meta("format_version");
    if (!version)
      throw RecordingError("recording " + path + ": no format_version: not a recording");
    if (*version != std::to_string(kFormatVersion)) {
      throw RecordingError("recording " + path + ": format version " + *version +
                           ", this build reads " + std::to_string(kFormatVersion));
    }
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

Reader::~Reader() {
  sqlite3_close(db_);
}

std::optional<std::string> Reader::meta(const std::string& key) const {
  std::optional<Statement> s;
  try {
    s.emplace(db_, "SELECT value FROM meta WHERE key = ?", path_);
  } catch (const RecordingError& e) {
    if (sqlite3_errcode(db_) == SQLITE_CORRUPT) throw;
    throw RecordingError(std::string(e.what()) + ": not a recording");
  }
  sqlite3_bind_text(s->get(), 1, key.c_str(), -1, SQLITE_TRANSIENT);
  if (!s->step()) return std::nullopt;
  return text(s->get(), 0);
}

std::uint64_t Reader::file_size_bytes() const {
  std::uint64_t size = std::filesystem::file_size(path_);
  if (std::filesystem::exists(path_ + "-wal")) size += std::filesystem::file_size(path_ + "-wal");
  return size;
}

std::vector<TopicSummary> Reader::topics() const {
  Statement s(db_,
              "SELECT t.name, t.type_name, t.qos, COUNT(s.id), COALESCE(SUM(LENGTH(s.data)),0),"
              " COALESCE(MIN(s.receive_time_ns),0), COALESCE(MAX(s.receive_time_ns),0),"
              " COALESCE(st.received,0), COALESCE(st.written,0), COALESCE(st.dropped,0),"
              " COALESCE(st.dds_lost,0), COALESCE(st.dds_rejected,0)"
              " FROM topics t LEFT JOIN samples s ON s.topic_id = t.id LEFT JOIN topic_stats st ON "
              "st.topic_id = t.id"
              " GROUP BY t.id ORDER BY t.name",
              path_);
  std::vector<TopicSummary> out;
  while (s.step()) {
    TopicSummary t;
    t.name = text(s.get(), 0);
    t.type_name = text(s.get(), 1);
    t.qos = text(s.get(), 2);
    t.count = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 3));
    t.bytes = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 4));
    t.first_receive_ns = sqlite3_column_int64(s.get(), 5);
    t.last_receive_ns = sqlite3_column_int64(s.get(), 6);
    t.stats.received = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 7));
    t.stats.written = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 8));
    t.stats.dropped = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 9));
    t.stats.dds_lost = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 10));
    t.stats.dds_rejected = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 11));
    out.push_back(std::move(t));
  }
  return out;
}

std::map<std::string, std::vector<std::string>> Reader::writers() const {
  Statement s(db_,
              "SELECT DISTINCT t.name, s.writer FROM samples s JOIN topics t ON t.id = s.topic_id"
              " ORDER BY t.name, s.writer",
              path_);
  std::map<std::string, std::vector<std::string>> out;
  while (s.step()) out[text(s.get(), 0)].push_back(text(s.get(), 1));
  return out;
}

void Reader::for_each(const std::vector<std::string>& topics, std::int64_t start_offset_ns,
                      const std::function<bool(const Sample&)>& visit) const {
  Statement first(db_, "SELECT COALESCE(MIN(receive_time_ns), 0) FROM samples", path_);
  const std::int64_t t0 = first.step() ? sqlite3_column_int64(first.get(), 0) : 0;
  Statement s(
      db_,
      "SELECT t.name, s.source_time_ns, s.receive_time_ns, s.writer, s.sequence_number, s.data"
      " FROM samples s JOIN topics t ON t.id = s.topic_id WHERE s.receive_time_ns >= ?"
      " ORDER BY s.receive_time_ns, s.id",
      path_);
  std::int64_t from_ns = 0;
  if (__builtin_add_overflow(t0, start_offset_ns, &from_ns)) {
    from_ns = start_offset_ns > 0 ? std::numeric_limits<std::int64_t>::max()
                                  : std::numeric_limits<std::int64_t>::min();
  }
  sqlite3_bind_int64(s.get(), 1, from_ns);
  while (s.step()) {
    Sample out;
    out.topic = text(s.get(), 0);
    if (!topics.empty() && std::find(topics.begin(), topics.end(), out.topic) == topics.end())
      continue;
    out.source_time_ns = sqlite3_column_int64(s.get(), 1);
    out.receive_time_ns = sqlite3_column_int64(s.get(), 2);
    out.writer = text(s.get(), 3);
    out.sequence_number = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 4));
    const auto* blob = static_cast<const std::uint8_t*>(sqlite3_column_blob(s.get(), 5));
    out.bytes.assign(blob, blob + sqlite3_column_bytes(s.get(), 5));
    if (!visit(out)) return;
  }
}

}  // namespace datethin::recording
