#pragma once
// Allocator settings for programs that handle camera frames (megabytes per sample, many per
// second).

#include <cstddef>

namespace datethin::runtime {

// glibc maps every block above 128 KiB afresh and unmaps it when freed, so each 3.7 MB frame
// buffer (DDS deserialisation, the recorder's copy, OpenCV's images) touches about 900 new pages.
// A page fault costs about 20 us on the virtual machines we run on: copying one 1280x960 frame
// took 42 ms instead of 0.3 ms. Keeping blocks up to `largest_block_bytes` in the heap, and not
// returning freed memory below `retain_bytes` to the system, lets the next frame reuse the pages.
// Resident memory then stays at its working-set high-water mark (flat under steady load).
// Returns false when the C library refused a setting (e.g. under a sanitizer's allocator).
bool reuse_freed_memory_for_large_buffers(std::size_t largest_block_bytes = std::size_t{32} << 20,
                                          std::size_t retain_bytes = std::size_t{256} << 20);

}  // namespace datethin::runtime
