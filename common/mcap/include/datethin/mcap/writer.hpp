#pragma once
// Writes an MCAP file as indexed readers expect it: header; schemas and channels as they are added;
// messages in chunks (compressed, each followed by its message indexes); then data end, a summary
// (schemas, channels, statistics, chunk indexes), summary offsets and the footer. A file cut before
// close() keeps every chunk written so far for a streaming reader.

#include "datethin/mcap/mcap.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace datethin::mcap {

struct WriterOptions {
  std::string profile;  // the spec's profile field; "" for none
  std::string library = "datethin";
  Compression compression = Compression::zstd;
  // A chunk is closed once its records reach this many bytes (uncompressed); the recorder also
  // closes one at least once a second (close_chunk).
  std::size_t chunk_size_bytes = 4U << 20U;
};

class Writer {
 public:
  // Creates or truncates `path`; throws std::runtime_error naming it when it cannot.
  Writer(const std::filesystem::path& path, WriterOptions options);
  ~Writer();  // closes the file if close() was not called (errors then are not reported)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Ids count from 1 (schema id 0 means "no schema" in the spec).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata);
  void write(const Message& message);
  // A Metadata record in the data section, indexed in the summary.
  void write_metadata(const Metadata& metadata);
  // Writes the open chunk now, if it has messages, and hands it to the OS (a kill keeps it).
  void close_chunk();
  // The last chunk, data end, summary and footer; the file is complete after it.
  void close();

  [[nodiscard]] const Statistics& statistics() const { return stats_; }
  [[nodiscard]] std::uint64_t bytes_written() const { return offset_; }

 private:
  void emit(std::span<const std::uint8_t> bytes);
  void emit(std::span<const std::uint8_t> bytes, std::uint32_t crc_of_bytes);
  void write_message_indexes(ChunkIndex& index);
  void write_summary();

  std::filesystem::path path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  Statistics stats_;
  std::vector<ChunkIndex> chunk_indexes_;
  struct MetadataIndex {
    std::uint64_t offset = 0, length = 0;
    std::string name;
  };
  std::vector<MetadataIndex> metadata_indexes_;
  // The open chunk: its records, time span and each channel's (log time, offset) entries.
  std::vector<std::uint8_t> chunk_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_entries_;
};

}  // namespace datethin::mcap
