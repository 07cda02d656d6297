#pragma once
// Index-parallel batch work for the dataset writers: every index in [0, count) is handed to
// exactly one worker thread; the results are written by index, so output does not depend on the
// thread count.

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace datethin::bunch {

// The number of threads for `count` items: `requested` (0 or less: the hardware's), at least 1,
// at most `count`.
inline int worker_count(int requested, int count) {
  const int hardware = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  return std::clamp(requested > 0 ? requested : hardware, 1, std::max(1, count));
}

// Calls `make_worker()` once on each of `threads` threads (per-thread state such as a renderer
// lives in what it returns) and the returned callable with each index. The first exception stops
// the other workers early and is rethrown here. `progress(done, count)`, if set, is called under
// a lock after each index.
template <class MakeWorker>
void parallel_for(int count, int threads, MakeWorker make_worker,
                  const std::function<void(int, int)>& progress = {}) {
  std::atomic<int> next{0};
  std::mutex mutex;  // guards `done`, `failure` and the progress callback
  int done = 0;
  std::exception_ptr failure;
  const auto run = [&]() {
    try {
      auto work = make_worker();
      for (int i = next.fetch_add(1); i < count; i = next.fetch_add(1)) {
        work(i);
        if (progress) {
          const std::lock_guard lock(mutex);
          progress(++done, count);
        }
      }
    } catch (...) {
      const std::lock_guard lock(mutex);
      if (!failure) failure = std::current_exception();
      next.store(count);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) pool.emplace_back(run);
  for (auto& thread : pool) thread.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace datethin::bunch
