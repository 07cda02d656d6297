#pragma once
// Reads an MCAP file: the summary through the footer (no scan), or every record front to back,
// which also reads a file cut short (a recording killed before close) up to its last whole record.

#include "datethin/mcap/mcap.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace datethin::mcap {

struct Summary {
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::optional<Statistics> statistics;
  std::vector<ChunkIndex> chunk_indexes;
};

// What a front-to-back read found.
struct Scan {
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<Metadata> metadata;
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  bool complete = false;         // data end, footer and trailing magic all there
  std::uint64_t good_bytes = 0;  // the file up to its last whole record
};

class Reader {
 public:
  // Throws FormatError naming the file when it does not start with the MCAP magic.
  explicit Reader(const std::filesystem::path& path);

  // The summary section found through the footer; nullopt when the file has no footer (cut short)
  // or its footer points at no summary.
  [[nodiscard]] std::optional<Summary> summary() const;
  // Every message in file order, chunks decompressed and their CRCs checked. `visit` returns
  // false to stop. A cut file ends the scan at its last whole record (complete = false).
  Scan scan(const std::function<bool(const Channel&, const Message&)>& visit) const;

  [[nodiscard]] std::uint64_t file_size_bytes() const { return size_; }

 private:
  [[nodiscard]] std::vector<std::uint8_t> read_at(std::uint64_t offset, std::uint64_t n) const;
  std::filesystem::path path_;
  std::uint64_t size_ = 0;
};

}  // namespace datethin::mcap
