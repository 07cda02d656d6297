#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "datethin/motion/dmp.hpp"
#include "datethin/motion/similarity.hpp"
#include "test_support.hpp"

// Counting global operator new for this binary: the step loop must not allocate.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace datethin::motion {
namespace {

constexpr std::size_t kSamples = 1000;
constexpr double kDemoTau = 2.0;
const Eigen::Vector3d kStart(0.5, 0.0, 1.0);
const Eigen::Vector3d kGoal(0.9, 0.2, 1.5);

double demo_dt() {
  return kDemoTau / static_cast<double>(kSamples - 1);
}

Dmp fit_demo(ShapeScaling scaling = ShapeScaling::none) {
  DmpConfig c;
  c.shape_scaling = scaling;
  return Dmp::fit(c, test::bump_demo(kSamples, kStart, kGoal), demo_dt());
}

TEST(MotionBasis, ActivationsAreNormalisedAndScaledByPhase) {
  const BasisSet b(50, 25.0 / 3.0);
  double act[50];
  for (double x : {1.0, 0.5, 0.1, 1e-3, 1e-6, 0.0}) {
    b.activations_dense(x, act);
    double sum = 0.0;
    for (double a : act) {
      EXPECT_GE(a, 0.0);
      sum += a;
    }
    EXPECT_NEAR(sum, x, 1e-15) << "x = " << x;
  }
}

TEST(MotionDmp, ReachesGoal) {
  const Dmp dmp = fit_demo();
  const double dt = 0.01;
  const auto states =
      rollout(dmp, kStart, kGoal, kDemoTau, dt, static_cast<int>(1.5 * kDemoTau / dt));
  EXPECT_LT((states.back().position_m - kGoal).norm(), 1e-4);
  EXPECT_LT(states.back().velocity_mps.norm(), 1e-3);
}

TEST(MotionDmp, ReachesNewGoal) {
  const Dmp dmp = fit_demo();
  const Eigen::Vector3d goal(0.7, -0.3, 1.2);
  const auto states = rollout(dmp, kStart, goal, 3.0, 0.005, 1000);
  EXPECT_LT((states.back().position_m - goal).norm(), 1e-4);
}

TEST(MotionDmp, ReproducesDemoOnItsOwnGrid) {
  const auto demo = test::bump_demo(kSamples, kStart, kGoal);
  const Dmp dmp = Dmp::fit(DmpConfig{}, demo, demo_dt());
  const auto states =
      rollout(dmp, kStart, kGoal, kDemoTau, demo_dt(), static_cast<int>(kSamples - 1));
  double sq = 0.0;
  for (std::size_t k = 0; k < kSamples; ++k) sq += (states[k].position_m - demo[k]).squaredNorm();
  const double rmse = std::sqrt(sq / static_cast<double>(kSamples));
  EXPECT_LT(rmse, 1e-5);
  EXPECT_LT((states.back().position_m - kGoal).norm(), 1e-5);
}

TEST(MotionDmp, TooFewBasisFunctionsShowReproductionError) {
  // The reproduction test can fail: with 4 basis functions the same demo is not reproduced to 1e-5.
  DmpConfig c;
  c.basis_count = 4;
  const auto demo = test::bump_demo(kSamples, kStart, kGoal);
  const Dmp dmp = Dmp::fit(c, demo, demo_dt());
  const auto states =
      rollout(dmp, kStart, kGoal, kDemoTau, demo_dt(), static_cast<int>(kSamples - 1));
  double worst = 0.0;
  for (std::size_t k = 0; k < kSamples; ++k)
    worst = std::max(worst, (states[k].position_m - demo[k]).norm());
  EXPECT_GT(worst, 1e-4);
}

TEST(MotionDmp, FiniteWhenGoalEqualsStart) {
  for (ShapeScaling scaling : {ShapeScaling::none, ShapeScaling::similarity}) {
    const Dmp dmp = fit_demo(scaling);
    EXPECT_TRUE(dmp.weights().allFinite());
    EXPECT_LT(dmp.weights().cwiseAbs().maxCoeff(), 100.0);  // no 1e34 weights
    const auto states = rollout(dmp, kStart, kStart, kDemoTau, 0.01, 400);
    for (const DmpState& s : states) {
      ASSERT_TRUE(s.position_m.allFinite());
      ASSERT_LT((s.position_m - kStart).norm(), 1.0);
    }
    EXPECT_LT((states.back().position_m - kStart).norm(), 1e-3);
  }
  // A demo whose own goal equals its start (a loop) fits with finite weights too.
  auto loop = test::bump_demo(kSamples, kStart, kStart, 0.2);
  const Dmp dmp = Dmp::fit(DmpConfig{}, loop, demo_dt());
  EXPECT_TRUE(dmp.weights().allFinite());
  const auto states =
      rollout(dmp, kStart, kStart, kDemoTau, demo_dt(), static_cast<int>(kSamples - 1));
  double max_dev = 0.0;
  for (std::size_t k = 0; k < kSamples; ++k)
    max_dev = std::max(max_dev, (states[k].position_m - loop[k]).norm());
  EXPECT_LT(max_dev, 1e-4);  // the shape is kept (Hoffmann form), not collapsed
}

TEST(MotionDmp, NearlyEqualGoalStaysBounded) {
  // A 1 cm goal shift from a start==goal demo: the (g - y0) division form blew up here.
  auto loop = test::bump_demo(kSamples, kStart, kStart, 0.2);
  const Dmp dmp = Dmp::fit(DmpConfig{}, loop, demo_dt());
  const Eigen::Vector3d goal = kStart + Eigen::Vector3d(0.01, 0.0, 0.0);
  const auto states = rollout(dmp, kStart, goal, kDemoTau, 0.01, 400);
  for (const DmpState& s : states) ASSERT_LT((s.position_m - kStart).norm(), 0.5);
  EXPECT_LT((states.back().position_m - goal).norm(), 1e-3);
}

TEST(MotionDmp, SimilarityScalingIsInvariantToTranslationScaleAndRotation) {
  const Dmp dmp = fit_demo(ShapeScaling::similarity);
  const Eigen::Vector3d offset(-0.3, 0.4, 0.1);
  const Eigen::Vector3d new_start = kStart + offset;
  const Eigen::Vector3d new_goal =
      new_start + 1.7 * (Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()) * (kGoal - kStart));
  const Similarity sim = similarity_for(kStart, kGoal, new_start, new_goal);
  const auto base = rollout(dmp, kStart, kGoal, kDemoTau, 0.01, 300);
  const auto moved = rollout(dmp, new_start, new_goal, kDemoTau, 0.01, 300);
  for (std::size_t k = 0; k < base.size(); ++k) {
    ASSERT_LT((sim.apply(base[k].position_m) - moved[k].position_m).norm(), 1e-9) << k;
  }
}

TEST(MotionDmp, HoffmannFormIsTranslationInvariant) {
  const Dmp dmp = fit_demo(ShapeScaling::none);
  const Eigen::Vector3d offset(0.2, -0.1, 0.3);
  const auto base = rollout(dmp, kStart, kGoal, 1.5, 0.01, 300);
  const auto moved = rollout(dmp, kStart + offset, kGoal + offset, 1.5, 0.01, 300);
  for (std::size_t k = 0; k < base.size(); ++k)
    ASSERT_LT((base[k].position_m + offset - moved[k].position_m).norm(), 1e-9);
}

TEST(MotionDmp, TauScalesTime) {
  const Dmp dmp = fit_demo();
  const auto fast = rollout(dmp, kStart, kGoal, 1.0, 0.001, 1000);
  const auto slow = rollout(dmp, kStart, kGoal, 2.0, 0.002, 1000);
  for (std::size_t k = 0; k < fast.size(); ++k) {
    ASSERT_LT((fast[k].position_m - slow[k].position_m).norm(), 1e-12);
    ASSERT_LT((fast[k].velocity_mps - 2.0 * slow[k].velocity_mps).norm(), 1e-9);
  }
}

TEST(MotionDmp, GoalChangeKeepsPositionAndVelocityContinuous) {
  const Dmp dmp = fit_demo();
  DmpRunner runner(dmp, kStart, kGoal, kDemoTau);
  const double dt = 0.004;
  for (int k = 0; k < 200; ++k) runner.step(dt);
  const DmpState before = runner.state();
  const Eigen::Vector3d new_goal = kGoal + Eigen::Vector3d(0.1, -0.15, 0.05);
  runner.set_goal(new_goal);
  runner.step(dt);
  const DmpState after = runner.state();
  // One step moves by about v dt; the jump bound is a few mm and a few cm/s at 4 ms.
  EXPECT_LT((after.position_m - before.position_m - dt * before.velocity_mps).norm(), 1e-3);
  EXPECT_LT((after.velocity_mps - before.velocity_mps).norm(), 0.05);
  for (int k = 0; k < 1500; ++k) runner.step(dt);
  EXPECT_LT((runner.state().position_m - new_goal).norm(), 1e-4);
}

TEST(MotionDmp, StepDoesNotAllocate) {
  const Dmp dmp = fit_demo(ShapeScaling::similarity);
  DmpRunner runner(dmp, kStart, kGoal, kDemoTau);
  const long before = g_allocations.load();
  for (int k = 0; k < 1000; ++k) runner.step(0.002);
  runner.set_goal(kGoal + Eigen::Vector3d(0.01, 0.0, 0.0));
  for (int k = 0; k < 100; ++k) runner.step(0.002);
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  // The counter works: a vector allocation is seen.
  const long c0 = g_allocations.load();
  void* volatile p = ::operator new(16);
  ::operator delete(p);
  EXPECT_EQ(g_allocations.load() - c0, 1);
}

TEST(MotionDmp, RejectsBadInput) {
  EXPECT_THROW(Dmp::fit(DmpConfig{}, std::vector<Eigen::Vector3d>(2), 0.01), std::invalid_argument);
  EXPECT_THROW(Dmp::fit(DmpConfig{}, test::bump_demo(10, kStart, kGoal), 0.0),
               std::invalid_argument);
  auto bad = test::bump_demo(10, kStart, kGoal);
  bad[3].y() = std::nan("");
  EXPECT_THROW(Dmp::fit(DmpConfig{}, bad, 0.01), std::invalid_argument);
  const Dmp dmp = fit_demo();
  EXPECT_THROW(DmpRunner(dmp, kStart, kGoal, 0.0), std::invalid_argument);
  const Dmp empty;
  EXPECT_THROW(DmpRunner(empty, kStart, kGoal, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace datethin::motion
