#include "datethin/runtime/memory.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <cstring>
#include <memory>

namespace {

long minor_page_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

// What a service does with each frame: the received sample and copies of it (fusion's image, the
// recorder's serialised bytes) are alive at once, then all are freed. Returns the page faults it
// took. (With one buffer glibc's adaptive threshold already reuses the pages; with several, the
// freed top of the heap exceeds its adaptive trim threshold and goes back to the system.)
long faults_for_one_frame(std::size_t bytes) {
  const long before = minor_page_faults();
  {
    auto received = std::make_unique<unsigned char[]>(bytes);
    std::memset(received.get(), 0x5a, bytes);
    auto image = std::make_unique<unsigned char[]>(bytes);
    std::memcpy(image.get(), received.get(), bytes);
    auto copy = std::make_unique<unsigned char[]>(bytes);
    std::memcpy(copy.get(), image.get(), bytes);
    // Keep the writes: the optimiser may not drop a buffer whose contents are read.
    volatile unsigned char sink = copy[bytes / 2];
    (void)sink;
  }
  return minor_page_faults() - before;
}

}  // namespace

TEST(Memory, AFreedFrameBuffersPagesAreReusedByTheNextFrame) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "a sanitizer's allocator ignores mallopt";
#else
  ASSERT_TRUE(datethin::runtime::reuse_freed_memory_for_large_buffers());
  constexpr std::size_t kFrameBytes = 1280 * 960 * 3;  // a 1280x960 bgr8 frame
  constexpr long kPages = static_cast<long>(kFrameBytes / 4096);
  (void)faults_for_one_frame(kFrameBytes);  // the first frame faults its pages in
  long later = 0;
  for (int i = 0; i < 5; ++i) later += faults_for_one_frame(kFrameBytes);
  // Without the setting every frame maps fresh memory and faults on each of its ~900 pages, once
  // per copy.
  EXPECT_LT(later, kPages / 4) << "frames after the first faulted in " << later << " pages in all";
#endif
}
