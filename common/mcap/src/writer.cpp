#include "datethin/mcap/writer.hpp"

#include "bytes.hpp"
#include "compression.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace datethin::mcap {

using detail::ByteWriter;

namespace {

void put_schema(ByteWriter& w, const Schema& s) {
  const std::size_t at = w.begin_record(Opcode::schema);
  w.u16(s.id);
  w.string(s.name);
  w.string(s.encoding);
  w.string(s.data);
  w.end_record(at);
}

void put_channel(ByteWriter& w, const Channel& c) {
  const std::size_t at = w.begin_record(Opcode::channel);
  w.u16(c.id);
  w.u16(c.schema_id);
  w.string(c.topic);
  w.string(c.message_encoding);
  w.string_map(c.metadata);
  w.end_record(at);
}

void put_statistics(ByteWriter& w, const Statistics& s) {
  const std::size_t at = w.begin_record(Opcode::statistics);
  w.u64(s.message_count);
  w.u16(s.schema_count);
  w.u32(s.channel_count);
  w.u32(s.attachment_count);
  w.u32(s.metadata_count);
  w.u32(s.chunk_count);
  w.u64(s.message_start_time_ns);
  w.u64(s.message_end_time_ns);
  const std::size_t counts = w.begin_u32_length();
  for (const auto& [channel, n] : s.channel_message_counts) {
    w.u16(channel);
    w.u64(n);
  }
  w.end_u32_length(counts);
  w.end_record(at);
}

void put_chunk_index(ByteWriter& w, const ChunkIndex& c) {
  const std::size_t at = w.begin_record(Opcode::chunk_index);
  w.u64(c.message_start_time_ns);
  w.u64(c.message_end_time_ns);
  w.u64(c.chunk_start_offset);
  w.u64(c.chunk_length);
  const std::size_t offsets = w.begin_u32_length();
  for (const auto& [channel, off] : c.message_index_offsets) {
    w.u16(channel);
    w.u64(off);
  }
  w.end_u32_length(offsets);
  w.u64(c.message_index_length);
  w.string(compression_name(c.compression));
  w.u64(c.compressed_size);
  w.u64(c.uncompressed_size);
  w.end_record(at);
}

}  // namespace

Writer::Writer(const std::filesystem::path& path, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr)
    throw std::runtime_error(path.string() + ": cannot create: " + std::strerror(errno));
  std::vector<std::uint8_t> head;
  ByteWriter w(head);
  w.raw(kMagic);
  const std::size_t at = w.begin_record(Opcode::header);
  w.string(options_.profile);
  w.string(options_.library);
  w.end_record(at);
  emit(head);
}

Writer::~Writer() {
  if (file_ == nullptr) return;
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor reports nothing; call close()
  }
  if (file_ != nullptr) std::fclose(file_);
}

void Writer::emit(std::span<const std::uint8_t> bytes) {
  emit(bytes, detail::crc32(bytes));
}

void Writer::emit(std::span<const std::uint8_t> bytes, std::uint32_t crc_of_bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
  data_crc_ = detail::crc32_combine(data_crc_, crc_of_bytes, bytes.size());
  offset_ += bytes.size();
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding,
                                 const std::string& data) {
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  std::vector<std::uint8_t> rec;
  ByteWriter w(rec);
  put_schema(w, s);
  emit(rec);
  schemas_.push_back(std::move(s));
  stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding,
                                  const std::map<std::string, std::string>& metadata) {
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding,
            metadata};
  std::vector<std::uint8_t> rec;
  ByteWriter w(rec);
  put_channel(w, c);
  emit(rec);
  channels_.push_back(std::move(c));
  stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
  return channels_.back().id;
}

void Writer::write(const Message& m) {
  if (m.channel_id == 0 || m.channel_id > channels_.size())
    throw std::invalid_argument("mcap: message on unknown channel " + std::to_string(m.channel_id));
  if (chunk_entries_.empty()) chunk_start_ns_ = chunk_end_ns_ = m.log_time_ns;
  chunk_start_ns_ = std::min(chunk_start_ns_, m.log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, m.log_time_ns);
  chunk_entries_[m.channel_id].emplace_back(m.log_time_ns, chunk_.size());
  ByteWriter w(chunk_);
  const std::size_t at = w.begin_record(Opcode::message);
  w.u16(m.channel_id);
  w.u32(m.sequence);
  w.u64(m.log_time_ns);
  w.u64(m.publish_time_ns);
  w.raw(m.data);
  w.end_record(at);

  if (stats_.message_count == 0)
    stats_.message_start_time_ns = stats_.message_end_time_ns = m.log_time_ns;
  stats_.message_start_time_ns = std::min(stats_.message_start_time_ns, m.log_time_ns);
  stats_.message_end_time_ns = std::max(stats_.message_end_time_ns, m.log_time_ns);
  ++stats_.message_count;
  ++stats_.channel_message_counts[m.channel_id];
  if (chunk_.size() >= options_.chunk_size_bytes) close_chunk();
}

void Writer::write_metadata(const Metadata& metadata) {
  std::vector<std::uint8_t> rec;
  ByteWriter w(rec);
  const std::size_t at = w.begin_record(Opcode::metadata);
  w.string(metadata.name);
  w.string_map(metadata.entries);
  w.end_record(at);
  metadata_indexes_.push_back({offset_, rec.size(), metadata.name});
  emit(rec);
  ++stats_.metadata_count;
}

void Writer::close_chunk() {
  if (chunk_entries_.empty()) return;
  ChunkIndex index;
  index.message_start_time_ns = chunk_start_ns_;
  index.message_end_time_ns = chunk_end_ns_;
  index.chunk_start_offset = offset_;
  index.compression = options_.compression;
  index.uncompressed_size = chunk_.size();
  // Uncompressed, the records are written as they are and their CRC is the data section's too:
  // one pass over the bytes, no copy.
  const std::uint32_t records_crc = detail::crc32(chunk_);
  std::vector<std::uint8_t> packed;
  if (options_.compression != Compression::none)
    packed = detail::compress(options_.compression, chunk_);
  const std::span<const std::uint8_t> body =
      options_.compression == Compression::none ? std::span<const std::uint8_t>(chunk_) : packed;
  index.compressed_size = body.size();

  const std::string_view compression = compression_name(options_.compression);
  std::vector<std::uint8_t> head;
  ByteWriter w(head);
  w.u8(static_cast<std::uint8_t>(Opcode::chunk));
  w.u64(8 + 8 + 8 + 4 + 4 + compression.size() + 8 + body.size());
  w.u64(chunk_start_ns_);
  w.u64(chunk_end_ns_);
  w.u64(chunk_.size());
  w.u32(records_crc);
  w.string(compression);
  w.u64(body.size());
  emit(head);
  emit(body, options_.compression == Compression::none ? records_crc : detail::crc32(body));
  index.chunk_length = head.size() + body.size();
  write_message_indexes(index);
  chunk_indexes_.push_back(std::move(index));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_entries_.clear();
  // A finished chunk is in the OS's hands, so a process killed after this keeps it.
  if (std::fflush(file_) != 0)
    throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
}

void Writer::write_message_indexes(ChunkIndex& index) {
  const std::uint64_t start = offset_;
  for (auto& [channel, entries] : chunk_entries_) {
    // Sorted by log time, as readers that merge channels expect; ties keep their file order.
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::uint8_t> rec;
    ByteWriter w(rec);
    const std::size_t at = w.begin_record(Opcode::message_index);
    w.u16(channel);
    const std::size_t list = w.begin_u32_length();
    for (const auto& [time_ns, at_offset] : entries) {
      w.u64(time_ns);
      w.u64(at_offset);
    }
    w.end_u32_length(list);
    w.end_record(at);
    index.message_index_offsets[channel] = offset_;
    emit(rec);
  }
  index.message_index_length = offset_ - start;
}

void Writer::write_summary() {
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  const std::uint64_t summary_start = offset_;
  struct Group {
    Opcode op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  const auto group = [&](Opcode op, const auto& write_records) {
    const std::uint64_t start = summary_start + out.size();
    write_records();
    if (summary_start + out.size() > start)
      groups.push_back({op, start, summary_start + out.size() - start});
  };
  group(Opcode::schema, [&] {
    for (const Schema& s : schemas_) put_schema(w, s);
  });
  group(Opcode::channel, [&] {
    for (const Channel& c : channels_) put_channel(w, c);
  });
  group(Opcode::statistics, [&] { put_statistics(w, stats_); });
  group(Opcode::metadata_index, [&] {
    for (const MetadataIndex& m : metadata_indexes_) {
      const std::size_t at = w.begin_record(Opcode::metadata_index);
      w.u64(m.offset);
      w.u64(m.length);
      w.string(m.name);
      w.end_record(at);
    }
  });
  group(Opcode::chunk_index, [&] {
    for (const ChunkIndex& c : chunk_indexes_) put_chunk_index(w, c);
  });
  const std::uint64_t summary_offset_start = summary_start + out.size();
  for (const Group& g : groups) {
    const std::size_t at = w.begin_record(Opcode::summary_offset);
    w.u8(static_cast<std::uint8_t>(g.op));
    w.u64(g.start);
    w.u64(g.length);
    w.end_record(at);
  }
  // The footer's CRC covers the summary up to and including summary_offset_start.
  w.u8(static_cast<std::uint8_t>(Opcode::footer));
  w.u64(8 + 8 + 4);  // written out: the CRC covers the length field too
  w.u64(summary_start);
  w.u64(summary_offset_start);
  w.u32(detail::crc32(out));
  w.raw(kMagic);
  emit(out);
}

void Writer::close() {
  if (file_ == nullptr) return;
  close_chunk();
  std::vector<std::uint8_t> end;
  ByteWriter w(end);
  const std::size_t at = w.begin_record(Opcode::data_end);
  w.u32(data_crc_);
  w.end_record(at);
  emit(end);
  write_summary();
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fflush(f) != 0 || std::fclose(f) != 0)
    throw std::runtime_error(path_.string() + ": cannot finish: " + std::strerror(errno));
}

}  // namespace datethin::mcap
