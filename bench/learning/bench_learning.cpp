// Benchmarks for datethin::learning. Run: build/bin/bench_learning
#include <benchmark/benchmark.h>

#include <cmath>

#include "datethin/learning/mlp.hpp"

namespace dl = datethin::learning;

namespace {

/// 800 tuples, 4 inputs in [0, 1], one smooth output: the thinning problem's shape.
void make_data(Eigen::Index n, Eigen::MatrixXf& x, Eigen::MatrixXf& y) {
  dl::Rng rng(7);
  x.resize(4, n);
  y.resize(1, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = 0; k < 4; ++k) x(k, i) = rng.uniform_float();
    y(0, i) = 0.5F + 0.3F * std::sin(3.0F * x(0, i)) * x(1, i) + 0.2F * x(2, i) * x(3, i);
  }
}

void BM_MlpEpoch(benchmark::State& state) {
  const auto layers = static_cast<int>(state.range(0));
  const auto neurons = static_cast<int>(state.range(1));
  Eigen::MatrixXf x, y;
  make_data(800, x, y);
  dl::Rng rng(1);
  dl::Mlp net({4, 1, layers, neurons}, dl::Initialisation::glorot_uniform, rng);
  dl::TrainingOptions options;
  options.max_epochs = 1;
  const Eigen::MatrixXf none(4, 0), none_y(1, 0);
  for (auto _ : state) {
    const auto history = dl::train_network(net, x, y, none, none_y, options, rng);
    benchmark::DoNotOptimize(history.training_mae.data());
  }
  state.SetLabel("800 tuples, batch 32, one epoch");
}
BENCHMARK(BM_MlpEpoch)->Args({9, 64})->Args({21, 128})->Args({33, 128})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
