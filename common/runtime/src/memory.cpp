#include "datethin/runtime/memory.hpp"

#include <malloc.h>
#include <climits>

namespace datethin::runtime {

bool reuse_freed_memory_for_large_buffers(std::size_t largest_block_bytes,
                                          std::size_t retain_bytes) {
  // mallopt takes an int; glibc caps the mmap threshold at 32 MiB on 64-bit (HEAP_MAX_SIZE / 2).
  const auto clamp = [](std::size_t v) { return static_cast<int>(v > INT_MAX ? INT_MAX : v); };
  const bool threshold = mallopt(M_MMAP_THRESHOLD, clamp(largest_block_bytes)) == 1;
  const bool trim = mallopt(M_TRIM_THRESHOLD, clamp(retain_bytes)) == 1;
  return threshold && trim;
}

}  // namespace datethin::runtime
