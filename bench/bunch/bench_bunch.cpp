// bunches/s for geometry only, and geometry + rendering at 640x480 and 1280x960.
//   build/bin/bench_bunch [--benchmark_filter=...]
#include <atomic>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"

namespace db = datethin::bunch;

namespace {

// A generator loop: one Bunch reused (no allocation once warm).
void BM_Geometry(benchmark::State& state) {
  std::uint64_t seed = 1;
  db::Bunch bunch;
  for (auto _ : state) {
    db::generate_bunch(db::Whorl::first, db::Epoch::first, seed++, bunch);
    benchmark::DoNotOptimize(bunch.spikelets.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["bunches_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Geometry)->Unit(benchmark::kMicrosecond);

// A fresh Bunch per call (allocates its buffers every time).
void BM_GeometryFresh(benchmark::State& state) {
  std::uint64_t seed = 1;
  for (auto _ : state) {
    const db::Bunch bunch = db::generate_bunch(db::Whorl::first, db::Epoch::first, seed++);
    benchmark::DoNotOptimize(bunch.spikelets.data());
  }
  state.counters["bunches_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GeometryFresh)->Unit(benchmark::kMicrosecond);

// Geometry + rendering; range(0) = width, range(1) = clutter.
void BM_GeometryAndRender(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(width, width * 3 / 4);
  db::RenderOptions options;
  options.clutter = state.range(1) != 0;
  db::BunchRenderer renderer;
  cv::Mat image;
  std::uint64_t seed = 1;
  db::Bunch bunch;
  for (auto _ : state) {
    db::generate_bunch(db::Whorl::first, db::Epoch::first, seed++, bunch);
    options.clutter_seed = seed;
    renderer.render(bunch, db::default_bunch_pose(bunch, camera), camera, options, image);
    benchmark::DoNotOptimize(image.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GeometryAndRender)
    ->Args({640, 0})
    ->Args({1280, 0})
    ->Args({640, 1})
    ->Args({1280, 1})
    ->Unit(benchmark::kMillisecond);

// Render only (geometry made once), 1280x960 clean.
void BM_RenderOnly(benchmark::State& state) {
  const db::PinholeCamera camera;
  const db::Bunch bunch = db::generate_bunch(db::Whorl::first, db::Epoch::first, 7);
  const auto pose = db::default_bunch_pose(bunch, camera);
  db::BunchRenderer renderer;
  cv::Mat image;
  for (auto _ : state) {
    renderer.render(bunch, pose, camera, {}, image);
    benchmark::DoNotOptimize(image.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderOnly)->Unit(benchmark::kMillisecond);

// All cores: range(0) = width (0: geometry only). Each benchmark iteration makes `per_thread`
// bunches on each of hardware_concurrency threads; the counter is total bunches per wall second.
void BM_AllCores(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  constexpr int per_thread = 20;
  std::uint64_t round = 0;
  for (auto _ : state) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        db::BunchRenderer renderer;
        cv::Mat image;
        db::Bunch bunch;
        const db::PinholeCamera camera =
            db::PinholeCamera{}.resized(std::max(width, 64), std::max(width, 64) * 3 / 4);
        for (int i = 0; i < per_thread; ++i) {
          const auto seed =
              (round * 1000 + static_cast<std::uint64_t>(t)) * 100 + static_cast<std::uint64_t>(i);
          db::generate_bunch(db::Whorl::first, db::Epoch::first, seed, bunch);
          if (width > 0)
            renderer.render(bunch, db::default_bunch_pose(bunch, camera), camera, {}, image);
          benchmark::DoNotOptimize(bunch.spikelets.data());
        }
      });
    }
    for (auto& th : pool) th.join();
    ++round;
  }
  state.counters["threads"] = threads;
  state.counters["bunches_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * threads * per_thread, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AllCores)->Arg(0)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
