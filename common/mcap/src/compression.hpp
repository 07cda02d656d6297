#pragma once
// Chunk compression: zstd frames and LZ4 frames (the MCAP spec's "zstd" and "lz4").

#include "datethin/mcap/mcap.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace datethin::mcap::detail {

[[nodiscard]] std::vector<std::uint8_t> compress(Compression c, std::span<const std::uint8_t> in);
// Throws FormatError when `in` does not decompress to exactly `uncompressed_size` bytes.
[[nodiscard]] std::vector<std::uint8_t> decompress(Compression c, std::span<const std::uint8_t> in,
                                                   std::uint64_t uncompressed_size);
[[nodiscard]] std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);
// The CRC of A followed by B, from crc32(A), crc32(B) and B's length, without reading either.
[[nodiscard]] std::uint32_t crc32_combine(std::uint32_t crc_a, std::uint32_t crc_b,
                                          std::uint64_t length_b);

}  // namespace datethin::mcap::detail
