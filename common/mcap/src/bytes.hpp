#pragma once
// MCAP's field encoding: little-endian integers, strings and byte arrays with a uint32 length,
// maps and arrays with a uint32 byte length, records as opcode + uint64 length + fields.

#include "datethin/mcap/mcap.hpp"

#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace datethin::mcap::detail {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}

  template <class T>
  void integer(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      out_.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
  }
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { integer(v); }
  void u32(std::uint32_t v) { integer(v); }
  void u64(std::uint64_t v) { integer(v); }
  void raw(std::span<const std::uint8_t> bytes) {
    out_.insert(out_.end(), bytes.begin(), bytes.end());
  }
  void raw(std::string_view text) { out_.insert(out_.end(), text.begin(), text.end()); }
  void string(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s);
  }
  void string_map(const std::map<std::string, std::string>& m) {
    const std::size_t at = begin_u32_length();
    for (const auto& [k, v] : m) {
      string(k);
      string(v);
    }
    end_u32_length(at);
  }
  // A uint32 byte length to fill in once what follows is written.
  std::size_t begin_u32_length() {
    const std::size_t at = out_.size();
    u32(0);
    return at;
  }
  void end_u32_length(std::size_t at) {
    patch(at, static_cast<std::uint32_t>(out_.size() - at - 4));
  }
  // A record: opcode and a uint64 length filled in by end_record.
  std::size_t begin_record(Opcode op) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t at = out_.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) { patch(at, static_cast<std::uint64_t>(out_.size() - at - 8)); }
  [[nodiscard]] std::size_t size() const { return out_.size(); }

 private:
  template <class T>
  void patch(std::size_t at, T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      out_[at + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i));
  }
  std::vector<std::uint8_t>& out_;
};

// Reads fields from a record's bytes; throws FormatError (naming `what`) past its end.
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, std::string what)
      : bytes_(bytes), what_(std::move(what)) {}

  template <class T>
  T integer() {
    need(sizeof(T));
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= std::uint64_t{bytes_[pos_ + i]} << (8 * i);
    pos_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::uint8_t u8() { return integer<std::uint8_t>(); }
  std::uint16_t u16() { return integer<std::uint16_t>(); }
  std::uint32_t u32() { return integer<std::uint32_t>(); }
  std::uint64_t u64() { return integer<std::uint64_t>(); }
  std::span<const std::uint8_t> raw(std::uint64_t n) {
    need(n);
    const auto out = bytes_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return out;
  }
  std::string string() {
    const auto s = raw(u32());
    return {s.begin(), s.end()};
  }
  std::map<std::string, std::string> string_map() {
    ByteReader entries(raw(u32()), what_);
    std::map<std::string, std::string> m;
    while (!entries.done()) {
      std::string k = entries.string();
      m[std::move(k)] = entries.string();
    }
    return m;
  }
  std::span<const std::uint8_t> rest() { return raw(bytes_.size() - pos_); }
  [[nodiscard]] bool done() const { return pos_ == bytes_.size(); }

 private:
  void need(std::uint64_t n) const {
    if (n > bytes_.size() - pos_) throw FormatError(what_ + ": a field runs past its record");
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  std::string what_;
};

}  // namespace datethin::mcap::detail
