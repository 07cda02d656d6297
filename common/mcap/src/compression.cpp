#include "compression.hpp"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <string>

namespace datethin::mcap {

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::none:
      return "";
    case Compression::zstd:
      return "zstd";
    case Compression::lz4:
      return "lz4";
  }
  return "";
}

namespace detail {

namespace {
// zstd level 1: the recorder compresses as it records, so speed matters more than the last percent.
constexpr int kZstdLevel = 1;
}  // namespace

std::vector<std::uint8_t> compress(Compression c, std::span<const std::uint8_t> in) {
  if (c == Compression::none) return {in.begin(), in.end()};
  std::vector<std::uint8_t> out;
  if (c == Compression::zstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), kZstdLevel);
    if (ZSTD_isError(n) != 0U) throw FormatError(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.contentSize = in.size();
  out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
  const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
  if (LZ4F_isError(n) != 0U) throw FormatError(std::string("lz4: ") + LZ4F_getErrorName(n));
  out.resize(n);
  return out;
}

namespace {
std::vector<std::uint8_t> lz4_decompress(std::span<const std::uint8_t> in, std::uint64_t size) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)) != 0U)
    throw FormatError("lz4: no decompression context");
  std::vector<std::uint8_t> out(size);
  std::size_t in_pos = 0, out_pos = 0;
  std::size_t hint = 1;
  while (hint != 0 && in_pos < in.size()) {
    std::size_t src = in.size() - in_pos, dst = out.size() - out_pos;
    hint = LZ4F_decompress(ctx, out.data() + out_pos, &dst, in.data() + in_pos, &src, nullptr);
    if (LZ4F_isError(hint) != 0U) {
      const std::string why = LZ4F_getErrorName(hint);
      LZ4F_freeDecompressionContext(ctx);
      throw FormatError("lz4: " + why);
    }
    in_pos += src;
    out_pos += dst;
    if (src == 0 && dst == 0) break;
  }
  LZ4F_freeDecompressionContext(ctx);
  if (out_pos != size || hint != 0) throw FormatError("lz4: the chunk is not one whole frame");
  return out;
}
}  // namespace

std::vector<std::uint8_t> decompress(Compression c, std::span<const std::uint8_t> in,
                                     std::uint64_t uncompressed_size) {
  if (c == Compression::none) {
    if (in.size() != uncompressed_size) throw FormatError("chunk size differs from its records");
    return {in.begin(), in.end()};
  }
  if (c == Compression::lz4) return lz4_decompress(in, uncompressed_size);
  std::vector<std::uint8_t> out(uncompressed_size);
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n) != 0U) throw FormatError(std::string("zstd: ") + ZSTD_getErrorName(n));
  if (n != uncompressed_size) throw FormatError("zstd: the chunk decompresses to another size");
  return out;
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  // zlib's crc32 takes uInt lengths: feed it in pieces below 4 GiB.
  constexpr std::size_t kPiece = 1U << 30;
  uLong c = crc;
  for (std::size_t at = 0; at < bytes.size(); at += kPiece) {
    const std::size_t n = std::min(kPiece, bytes.size() - at);
    c = ::crc32(c, bytes.data() + at, static_cast<uInt>(n));
  }
  return static_cast<std::uint32_t>(c);
}

std::uint32_t crc32_combine(std::uint32_t crc_a, std::uint32_t crc_b, std::uint64_t length_b) {
  return static_cast<std::uint32_t>(::crc32_combine(crc_a, crc_b, static_cast<z_off_t>(length_b)));
}

}  // namespace detail
}  // namespace datethin::mcap
