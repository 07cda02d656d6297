#include "datethin/runtime/partition.hpp"

#include <charconv>
#include <stdexcept>

namespace datethin::runtime {

namespace {
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

bool parse_number(const std::string& text, std::uint32_t& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end && !text.empty();
}
}  // namespace

Partition Partition::parse(const std::string& text) {
  const auto slash = text.find('/');
  Partition p;
  if (slash == std::string::npos || !parse_number(text.substr(0, slash), p.index) ||
      !parse_number(text.substr(slash + 1), p.count)) {
    throw std::invalid_argument("partition '" + text + "': expected K/N, e.g. 2/3");
  }
  if (p.count < 1 || p.count > 1024 || p.index < 1 || p.index > p.count) {
    throw std::invalid_argument("partition '" + text + "': need 1 <= K <= N <= 1024");
  }
  return p;
}

bool Partition::owns(std::uint64_t task_id) const {
  return count == 1 || mix(task_id) % count == index - 1;
}

std::string Partition::to_string() const {
  return std::to_string(index) + "/" + std::to_string(count);
}

}  // namespace datethin::runtime
