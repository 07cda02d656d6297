// DMP benchmarks (issue 6 goals: step < 1 us, 1000-step rollout < 0.3 ms, fit from a 1000-sample
// demo < 1 ms, reproduction error <= 1e-5 m). 3-D, 50 basis functions, shipped thinning approach
// demo.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>

#include "datethin/motion/dmp.hpp"
#include "datethin/motion/tdmp.hpp"

namespace {

using namespace datethin::motion;

const TypicalTrajectory& demo() {
  static const TypicalTrajectory t =
      load_typical_trajectory(std::string(DATETHIN_MOTION_DATA_DIR) + "/thinning_approach.csv");
  return t;
}
double demo_dt() {
  return demo().duration_s() / static_cast<double>(demo().size() - 1);
}
const Dmp& fitted() {
  static const Dmp d = Dmp::fit(DmpConfig{}, demo().position_m, demo_dt());
  return d;
}

void BM_DmpStep(benchmark::State& state) {
  const Dmp& dmp = fitted();
  const double dt = demo_dt();
  DmpRunner runner(dmp, demo().start(), demo().goal(), demo().duration_s());
  int k = 0;
  for (auto _ : state) {
    if (++k == 1000) {  // stay within one movement so the phase covers [1, exp(-alpha_x)]
      runner = DmpRunner(dmp, demo().start(), demo().goal(), demo().duration_s());
      k = 0;
    }
    runner.step(dt);
    benchmark::DoNotOptimize(runner.state().position_m.data());
  }
}
BENCHMARK(BM_DmpStep);

void BM_DmpRollout1000(benchmark::State& state) {
  const Dmp& dmp = fitted();
  for (auto _ : state) {
    auto states = rollout(dmp, demo().start(), demo().goal(), demo().duration_s(), demo_dt(), 1000);
    benchmark::DoNotOptimize(states.data());
  }
}
BENCHMARK(BM_DmpRollout1000)->Unit(benchmark::kMicrosecond);

void BM_DmpFit1000Samples(benchmark::State& state) {
  for (auto _ : state) {
    Dmp d = Dmp::fit(DmpConfig{}, demo().position_m, demo_dt());
    benchmark::DoNotOptimize(d.weights().data());
  }
}
BENCHMARK(BM_DmpFit1000Samples)->Unit(benchmark::kMicrosecond);

void BM_TdmpPlan(benchmark::State& state) {
  const TdmpPlanner planner(demo());
  PlanRequest r;
  r.start_m = demo().start() + Eigen::Vector3d(0.05, -0.1, 0.0);
  r.goal_m = demo().goal() + Eigen::Vector3d(-0.1, 0.05, 0.1);
  r.tau_s = demo().duration_s();
  r.dt_s = demo_dt();
  for (auto _ : state) {
    datethin::runtime::Result<Plan> res = planner.plan(r);
    benchmark::DoNotOptimize(res.ok() ? res->trajectory.waypoints.data() : nullptr);
  }
}
BENCHMARK(BM_TdmpPlan)->Unit(benchmark::kMicrosecond);

void print_reproduction_error() {
  const auto states = rollout(fitted(), demo().start(), demo().goal(), demo().duration_s(),
                              demo_dt(), static_cast<int>(demo().size() - 1));
  double sq = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < demo().size(); ++k) {
    const double e = (states[k].position_m - demo().position_m[k]).norm();
    sq += e * e;
    worst = std::max(worst, e);
  }
  std::printf(
      "reproduction of thinning_approach.csv (%zu samples, %d basis functions): RMSE %.3g m, max "
      "%.3g m, "
      "goal error %.3g m\n",
      demo().size(), fitted().config().basis_count,
      std::sqrt(sq / static_cast<double>(demo().size())), worst,
      (states.back().position_m - demo().goal()).norm());
}

}  // namespace

int main(int argc, char** argv) {
  print_reproduction_error();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
