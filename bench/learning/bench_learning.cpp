// Benchmarks for datethin::learning. Run: build/bin/bench_learning
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "datethin/learning/complexity.hpp"
#include "datethin/learning/half_mlp.hpp"
#include "datethin/learning/kernel_regression.hpp"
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
  // Ten epochs per iteration: a training run allocates its buffers once and then runs up to 1000
  // epochs, so the set-up is not part of an epoch. "Time" is per ten epochs; "epoch" per epoch.
  constexpr int kEpochs = 10;
  dl::TrainingOptions options;
  options.max_epochs = kEpochs;
  const Eigen::MatrixXf none(4, 0), none_y(1, 0);
  for (auto _ : state) {
    const auto history = dl::train_network(net, x, y, none, none_y, options, rng);
    benchmark::DoNotOptimize(history.training_mae.data());
  }
  state.counters["epoch_s"] = benchmark::Counter(
      kEpochs, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel("800 tuples, batch 32, 10 epochs per iteration");
}
BENCHMARK(BM_MlpEpoch)
    ->Args({9, 64})
    ->Args({21, 128})
    ->Args({33, 128})
    ->Unit(benchmark::kMillisecond);

/// One sample through `net` (Mlp or HalfPrecisionMlp), normalised input, no allocation.
template <typename Network>
void time_single_sample(benchmark::State& state, const Network& net) {
  dl::MlpWorkspace ws;
  Eigen::VectorXf x = Eigen::VectorXf::Constant(4, 0.3F), y(1);
  for (auto _ : state) {
    net.forward(x, y, ws);
    benchmark::DoNotOptimize(y.data());
    x(0) = y(0) * 1e-9F + 0.3F;  // a data dependence so the call is not hoisted
  }
}

dl::Mlp bench_network(const benchmark::State& state) {
  dl::Rng rng(1);
  return {{4, 1, static_cast<int>(state.range(0)), static_cast<int>(state.range(1))},
          dl::Initialisation::glorot_uniform,
          rng};
}

void BM_MlpSingleSample(benchmark::State& state) {
  time_single_sample(state, bench_network(state));
  state.SetLabel("normalised input, no allocation");
}
BENCHMARK(BM_MlpSingleSample)
    ->Args({9, 64})
    ->Args({21, 128})
    ->Args({33, 128})
    ->Unit(benchmark::kMicrosecond);

void BM_MlpBatch200(benchmark::State& state) {
  dl::Rng rng(1);
  const dl::Mlp net({4, 1, 21, 128}, dl::Initialisation::glorot_uniform, rng);
  const Eigen::MatrixXf x = Eigen::MatrixXf::Constant(4, 200, 0.3F);
  for (auto _ : state) {
    const Eigen::MatrixXf y = net.forward(x);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_MlpBatch200)->Unit(benchmark::kMicrosecond);

void BM_MlpSingleSampleHalf(benchmark::State& state) {
  const dl::HalfPrecisionMlp half(bench_network(state));
  time_single_sample(state, half);
  state.SetLabel("float16 weights (" + std::to_string(half.weight_bytes() / 1024) +
                 " KiB), float32 math, zero units skipped");
}
BENCHMARK(BM_MlpSingleSampleHalf)
    ->Args({9, 64})
    ->Args({21, 128})
    ->Args({33, 128})
    ->Unit(benchmark::kMicrosecond);

dl::Dataset kernel_data(Eigen::Index n) {
  Eigen::MatrixXf x, y;
  make_data(n, x, y);
  return dl::Dataset{{"a", "b", "c", "d"}, {"y"}, x.transpose(), y.transpose()};
}

void BM_KernelPredict(benchmark::State& state) {
  const dl::Dataset d = kernel_data(800);
  dl::KernelOptions options;
  options.bandwidths = {0.2F};
  options.ridges = {1e-3F};
  const auto model =
      state.range(0) == 0 ? dl::fit_nadaraya_watson(d, options) : dl::fit_kernel_ridge(d, options);
  const Eigen::RowVectorXf x = d.inputs.row(3);
  for (auto _ : state) {
    const Eigen::RowVectorXf y = model.predict(x);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetLabel(state.range(0) == 0 ? "Nadaraya-Watson, 800 centres, 1 sample"
                                     : "kernel ridge, 800 centres, 1 sample");
}
BENCHMARK(BM_KernelPredict)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_KernelRidgeFit(benchmark::State& state) {
  const dl::Dataset d = kernel_data(800);
  for (auto _ : state) {
    const auto model = dl::fit_kernel_ridge(d);
    benchmark::DoNotOptimize(model.coefficients.data());
  }
  state.SetLabel("800 tuples, 18 bandwidths x 9 ridges, exact LOO");
}
BENCHMARK(BM_KernelRidgeFit)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_Lle(benchmark::State& state) {
  dl::Rng rng(3);
  const Eigen::MatrixXf x =
      Eigen::MatrixXf::NullaryExpr(800, 5, [&]() { return rng.uniform_float(); });
  for (auto _ : state) {
    const auto r = dl::locally_linear_embedding(x);
    benchmark::DoNotOptimize(r.embedding.data());
  }
  state.SetLabel("800 x 5, k = 12, 3-D");
}
BENCHMARK(BM_Lle)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
