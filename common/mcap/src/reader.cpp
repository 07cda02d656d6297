#include "datethin/mcap/reader.hpp"

#include "bytes.hpp"
#include "compression.hpp"

#include <cstring>
#include <fstream>
#include <map>

namespace datethin::mcap {

using detail::ByteReader;

namespace {

constexpr std::uint64_t kRecordPrefix = 9;  // opcode + uint64 length
constexpr std::uint64_t kFooterRecord = kRecordPrefix + 20;

Schema parse_schema(ByteReader& r) {
  Schema s;
  s.id = r.u16();
  s.name = r.string();
  s.encoding = r.string();
  s.data = r.string();
  return s;
}

Channel parse_channel(ByteReader& r) {
  Channel c;
  c.id = r.u16();
  c.schema_id = r.u16();
  c.topic = r.string();
  c.message_encoding = r.string();
  c.metadata = r.string_map();
  return c;
}

Compression parse_compression(const std::string& name, const std::string& what) {
  if (name.empty()) return Compression::none;
  if (name == "zstd") return Compression::zstd;
  if (name == "lz4") return Compression::lz4;
  throw FormatError(what + ": unknown chunk compression '" + name + "'");
}

Statistics parse_statistics(ByteReader& r) {
  Statistics s;
  s.message_count = r.u64();
  s.schema_count = r.u16();
  s.channel_count = r.u32();
  s.attachment_count = r.u32();
  s.metadata_count = r.u32();
  s.chunk_count = r.u32();
  s.message_start_time_ns = r.u64();
  s.message_end_time_ns = r.u64();
  ByteReader counts(r.raw(r.u32()), "statistics");
  while (!counts.done()) {
    const std::uint16_t channel = counts.u16();
    s.channel_message_counts[channel] = counts.u64();
  }
  return s;
}

ChunkIndex parse_chunk_index(ByteReader& r, const std::string& what) {
  ChunkIndex c;
  c.message_start_time_ns = r.u64();
  c.message_end_time_ns = r.u64();
  c.chunk_start_offset = r.u64();
  c.chunk_length = r.u64();
  ByteReader offsets(r.raw(r.u32()), what);
  while (!offsets.done()) {
    const std::uint16_t channel = offsets.u16();
    c.message_index_offsets[channel] = offsets.u64();
  }
  c.message_index_length = r.u64();
  c.compression = parse_compression(r.string(), what);
  c.compressed_size = r.u64();
  c.uncompressed_size = r.u64();
  return c;
}

// Calls `each(opcode, body)` for every record in `bytes`; a record cut short ends it (returns the
// bytes taken).
template <class Each>
std::uint64_t for_each_record(std::span<const std::uint8_t> bytes, const Each& each) {
  std::uint64_t at = 0;
  while (bytes.size() - at >= kRecordPrefix) {
    ByteReader head(bytes.subspan(at, kRecordPrefix), "record");
    const auto op = static_cast<Opcode>(head.u8());
    const std::uint64_t length = head.u64();
    if (length > bytes.size() - at - kRecordPrefix) break;
    const auto body = bytes.subspan(at + kRecordPrefix, static_cast<std::size_t>(length));
    at += kRecordPrefix + length;
    if (!each(op, body)) break;
  }
  return at;
}

}  // namespace

Reader::Reader(const std::filesystem::path& path) : path_(path) {
  std::error_code ec;
  size_ = std::filesystem::file_size(path, ec);
  if (ec) throw FormatError(path.string() + ": " + ec.message());
  const auto magic = read_at(0, std::min<std::uint64_t>(size_, kMagic.size()));
  if (magic.size() != kMagic.size() || std::memcmp(magic.data(), kMagic.data(), kMagic.size()) != 0)
    throw FormatError(path.string() + ": not an MCAP file (no MCAP magic at its start)");
}

std::vector<std::uint8_t> Reader::read_at(std::uint64_t offset, std::uint64_t n) const {
  std::ifstream in(path_, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(n));
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(n));
  if (static_cast<std::uint64_t>(in.gcount()) != n)
    throw FormatError(path_.string() + ": cannot read " + std::to_string(n) + " bytes at offset " +
                      std::to_string(offset));
  return out;
}

std::optional<Summary> Reader::summary() const {
  if (size_ < kMagic.size() * 2 + kFooterRecord) return std::nullopt;
  const auto tail = read_at(size_ - kMagic.size() - kFooterRecord, kFooterRecord + kMagic.size());
  if (std::memcmp(tail.data() + kFooterRecord, kMagic.data(), kMagic.size()) != 0 ||
      tail[0] != static_cast<std::uint8_t>(Opcode::footer))
    return std::nullopt;
  ByteReader footer(std::span<const std::uint8_t>(tail).subspan(kRecordPrefix, 20),
                    path_.string() + ": footer");
  const std::uint64_t summary_start = footer.u64();
  const std::uint64_t summary_offset_start = footer.u64();
  const std::uint32_t summary_crc = footer.u32();
  const std::uint64_t footer_at = size_ - kMagic.size() - kFooterRecord;
  if (summary_start == 0) return std::nullopt;
  if (summary_start > footer_at || summary_offset_start > footer_at)
    throw FormatError(path_.string() + ": the footer points past itself");
  const auto section = read_at(summary_start, footer_at - summary_start);
  if (summary_crc != 0) {
    auto covered = section;
    covered.insert(covered.end(), tail.begin(), tail.begin() + kRecordPrefix + 16);
    if (detail::crc32(covered) != summary_crc)
      throw FormatError(path_.string() + ": the summary's CRC does not match");
  }
  Summary s;
  const std::string what = path_.string() + ": summary";
  for_each_record(section, [&](Opcode op, std::span<const std::uint8_t> body) {
    ByteReader r(body, what);
    if (op == Opcode::schema) s.schemas.push_back(parse_schema(r));
    if (op == Opcode::channel) s.channels.push_back(parse_channel(r));
    if (op == Opcode::statistics) s.statistics = parse_statistics(r);
    if (op == Opcode::chunk_index) s.chunk_indexes.push_back(parse_chunk_index(r, what));
    return true;
  });
  return s;
}

Scan Reader::scan(const std::function<bool(const Channel&, const Message&)>& visit) const {
  Scan scan;
  std::map<std::uint16_t, Channel> channels;
  const std::string what = path_.string();
  bool go_on = true;
  const auto on_message = [&](std::span<const std::uint8_t> body) {
    ByteReader r(body, what + ": message");
    Message m;
    m.channel_id = r.u16();
    m.sequence = r.u32();
    m.log_time_ns = r.u64();
    m.publish_time_ns = r.u64();
    m.data = r.rest();
    const auto c = channels.find(m.channel_id);
    if (c == channels.end())
      throw FormatError(what + ": a message on channel " + std::to_string(m.channel_id) +
                        " before its Channel record");
    ++scan.messages;
    go_on = visit(c->second, m);
    return go_on;
  };
  bool in_summary = false;  // after DataEnd: the summary repeats the schemas and channels
  const auto on_record = [&](Opcode op, std::span<const std::uint8_t> body) -> bool {
    ByteReader r(body, what);
    if (in_summary && op != Opcode::footer) return true;
    switch (op) {
      case Opcode::data_end:
        in_summary = true;
        break;
      case Opcode::schema:
        scan.schemas.push_back(parse_schema(r));
        break;
      case Opcode::channel: {
        Channel c = parse_channel(r);
        channels[c.id] = c;
        scan.channels.push_back(std::move(c));
        break;
      }
      case Opcode::message:
        return on_message(body);
      case Opcode::chunk: {
        r.u64();
        r.u64();
        const std::uint64_t size = r.u64();
        const std::uint32_t crc = r.u32();
        const Compression c = parse_compression(r.string(), what);
        const auto records = detail::decompress(c, r.raw(r.u64()), size);
        if (crc != 0 && detail::crc32(records) != crc)
          throw FormatError(what + ": a chunk's CRC does not match its records");
        ++scan.chunks;
        for_each_record(records, [&](Opcode inner, std::span<const std::uint8_t> b) {
          if (inner == Opcode::message) return on_message(b);
          ByteReader ir(b, what);
          if (inner == Opcode::schema) scan.schemas.push_back(parse_schema(ir));
          if (inner == Opcode::channel) {
            Channel ch = parse_channel(ir);
            channels[ch.id] = ch;
            scan.channels.push_back(std::move(ch));
          }
          return true;
        });
        return go_on;
      }
      case Opcode::metadata: {
        Metadata m;
        m.name = r.string();
        m.entries = r.string_map();
        scan.metadata.push_back(std::move(m));
        break;
      }
      case Opcode::footer:
        scan.complete = true;
        return false;
      default:
        break;
    }
    return true;
  };
  // Record by record from the start, so a recording of any size reads in bounded memory.
  std::ifstream in(path_, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(kMagic.size()));
  std::uint64_t at = kMagic.size();
  std::vector<std::uint8_t> record;
  while (size_ - at >= kRecordPrefix) {
    std::uint8_t head[kRecordPrefix];
    in.read(reinterpret_cast<char*>(head), kRecordPrefix);
    ByteReader h(head, what);
    const auto op = static_cast<Opcode>(h.u8());
    const std::uint64_t length = h.u64();
    if (!in || length > size_ - at - kRecordPrefix) break;
    record.resize(static_cast<std::size_t>(length));
    in.read(reinterpret_cast<char*>(record.data()), static_cast<std::streamsize>(length));
    if (!in) break;
    at += kRecordPrefix + length;
    if (!on_record(op, record)) break;
  }
  scan.good_bytes = at;
  if (scan.complete) {
    char magic[kMagic.size()];
    in.read(magic, kMagic.size());
    scan.complete =
        in && size_ - at == kMagic.size() && std::memcmp(magic, kMagic.data(), kMagic.size()) == 0;
    if (scan.complete) scan.good_bytes = size_;
  }
  return scan;
}

}  // namespace datethin::mcap
