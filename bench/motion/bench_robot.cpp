// HP6 kinematics and follower costs, for choosing arm-sim's control rate.
#include <benchmark/benchmark.h>

#include <random>

#include "datethin/robot/arm_follower.hpp"

namespace {
using namespace datethin::robot;

void BM_Hp6Forward(benchmark::State& state) {
  const Hp6Kinematics k;
  JointVector q = JointVector::Constant(0.1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(k.forward(q).translation().data());
    q[0] += 1e-9;
  }
}
BENCHMARK(BM_Hp6Forward);

void BM_Hp6IkPositionFromHome(benchmark::State& state) {
  const Hp6Kinematics k;
  std::mt19937_64 rng(1);
  const Eigen::Vector3d target(0.8, 0.2, 1.2);
  for (auto _ : state) {
    const auto ik = k.solve_position(target, k.home(), IkOptions{}, &rng);
    benchmark::DoNotOptimize(ik.ok() ? ik->joint_position_rad.data() : nullptr);
  }
}
BENCHMARK(BM_Hp6IkPositionFromHome)->Unit(benchmark::kMicrosecond);

void BM_FollowerStep(benchmark::State& state) {
  const Hp6Kinematics k;
  const FollowerConfig cfg;
  const Eigen::Vector3d a = k.forward(k.home()).translation();
  datethin::motion::Trajectory t;
  for (int i = 0; i <= 1000; ++i) {
    datethin::motion::Waypoint w;
    w.time_s = i * 0.004;
    w.position_m = a + Eigen::Vector3d(0.1, 0.1, 0.1) * (i / 1000.0);
    t.waypoints.push_back(w);
  }
  ArmFollower arm(k, cfg, k.home());
  double now = 0.0;
  std::uint64_t id = 0;
  arm.submit({++id, 1, t});
  for (auto _ : state) {
    if (arm.step(now += cfg.control_period_s)) {
      state.PauseTiming();
      arm = ArmFollower(k, cfg, k.home());
      arm.submit({++id, 1, t});
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_FollowerStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
