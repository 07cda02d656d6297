#pragma once
// Base64 (RFC 4648, with padding): octet sequences in JSON, for the topics' JSON form and for
// Foxglove's JSON messages.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace datethin::runtime {

[[nodiscard]] std::string base64_encode(std::span<const std::uint8_t> bytes);
// Throws std::invalid_argument naming what is wrong (length, a character and its position).
[[nodiscard]] std::vector<std::uint8_t> base64_decode(std::string_view text);

}  // namespace datethin::runtime
