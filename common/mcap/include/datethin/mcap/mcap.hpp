#pragma once
// The records of an MCAP file (https://mcap.dev/spec, version 0) that this project writes and
// reads: schemas, channels, messages in compressed chunks with their indexes, statistics and the
// summary.

#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace datethin::mcap {

inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};

enum class Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

// A file that is not MCAP, or an MCAP file this reader cannot follow; the message names the file
// and the offset.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Compression : std::uint8_t { none, zstd, lz4 };
// The chunk's compression field: "", "zstd" or "lz4".
[[nodiscard]] std::string_view compression_name(Compression c);

struct Schema {
  std::uint16_t id = 0;
  std::string name;      // "datethin::CameraFrame"
  std::string encoding;  // "omgidl", "jsonschema"
  std::string data;      // the schema text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // "cdr", "json"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;      // when it was received (recorded)
  std::uint64_t publish_time_ns = 0;  // when it was sent
  std::span<const std::uint8_t> data;
};

// A named map of strings: what a file says about itself (the recorder's per-topic loss counts, the
// topics' contract).
struct Metadata {
  std::string name;
  std::map<std::string, std::string> entries;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex {
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::uint64_t chunk_start_offset = 0;                          // of the Chunk record in the file
  std::uint64_t chunk_length = 0;                                // the whole record
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  // channel -> its MessageIndex
  std::uint64_t message_index_length = 0;
  Compression compression = Compression::none;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

}  // namespace datethin::mcap
