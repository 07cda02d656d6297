#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "datethin/learning/kernel_regression.hpp"
#include "datethin/learning/metrics.hpp"
#include "test_support.hpp"

namespace dl = datethin::learning;

namespace {

/// y = 2 + sin(frequency * pi * x) + Gaussian noise, x in [0, 1].
dl::Dataset wave(Eigen::Index n, float frequency, float noise, std::uint64_t seed) {
  dl::Rng rng(seed);
  dl::Dataset d{{"x"}, {"y"}, Eigen::MatrixXf(n, 1), Eigen::MatrixXf(n, 1)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const float x = rng.uniform_float();
    d.inputs(i, 0) = x;
    d.outputs(i, 0) = 2.0F + std::sin(frequency * std::numbers::pi_v<float> * x) +
                      noise * static_cast<float>(rng.normal());
  }
  return d;
}

}  // namespace

TEST(LearningNadarayaWatson, LeaveOneOutPicksAnInteriorBandwidthThatShrinksForFasterFunctions) {
  dl::KernelFitReport slow_report, fast_report;
  const auto slow = dl::fit_nadaraya_watson(wave(300, 1.0F, 0.05F, 1), {}, &slow_report);
  const auto fast = dl::fit_nadaraya_watson(wave(300, 6.0F, 0.05F, 1), {}, &fast_report);
  // Not at the edges of the candidate grid: CV found a real minimum.
  EXPECT_GT(fast.bandwidth, fast_report.bandwidths.front());
  EXPECT_LT(fast.bandwidth, fast_report.bandwidths.back());
  EXPECT_GT(slow.bandwidth, slow_report.bandwidths.front());
  EXPECT_LT(fast.bandwidth, slow.bandwidth);
  EXPECT_LT(fast.bandwidth, 0.1F);
  EXPECT_EQ(fast_report.cross_validation_mae.minCoeff(), fast_report.best_mae);
}

TEST(LearningNadarayaWatson, PredictsTheSmoothFunctionAndStaysFiniteFarAway) {
  const dl::Dataset train = wave(300, 2.0F, 0.05F, 3);
  const dl::Dataset test = wave(200, 2.0F, 0.0F, 4);
  const auto model = dl::fit_nadaraya_watson(train);
  const auto report = dl::evaluate(test.outputs, model.predict(test.inputs),
                                   train.outputs.colwise().mean(), {"y"}, {"cm"});
  EXPECT_LT(report.outputs[0].model, 0.2 * report.outputs[0].trivial);
  const Eigen::RowVectorXf far = Eigen::RowVectorXf::Constant(1, 100.0F);
  EXPECT_TRUE(model.predict(far).allFinite());
}

TEST(LearningKernelRidge, ComesCloseToTheNoiseFloorOnASmoothTask) {
  const float noise = 0.05F;
  const dl::Dataset train = wave(300, 2.0F, noise, 5);
  const dl::Dataset test =
      wave(300, 2.0F, 0.0F, 6);  // noise-free truth: error is the model's alone
  dl::KernelFitReport report;
  const auto model = dl::fit_kernel_ridge(train, {}, &report);
  const double mae =
      dl::mean_absolute_error(test.outputs.col(0), model.predict(test.inputs).col(0));
  // A perfect estimate from noisy labels still carries part of the noise; E|noise| = 0.04.
  EXPECT_LT(mae, 0.8 * static_cast<double>(noise))
      << "bandwidth " << static_cast<double>(model.bandwidth) << " ridge "
      << static_cast<double>(model.ridge);
  EXPECT_GT(model.ridge, 0.0F);
  const auto nw = dl::fit_nadaraya_watson(train);
  const double nw_mae =
      dl::mean_absolute_error(test.outputs.col(0), nw.predict(test.inputs).col(0));
  EXPECT_LT(mae, nw_mae);  // ridge handles the boundary better than a local average
}

TEST(LearningKernelRidge, WithATinyRidgeInterpolatesTheTrainingPoints) {
  const dl::Dataset train = wave(40, 2.0F, 0.0F, 7);
  dl::KernelOptions options;
  options.bandwidths = {0.1F};
  options.ridges = {1e-7F};
  const auto model = dl::fit_kernel_ridge(train, options);
  const Eigen::MatrixXf p = model.predict(train.inputs);
  EXPECT_LT((p - train.outputs).cwiseAbs().maxCoeff(), 1e-3F);
}

TEST(LearningKernelRegression, RejectsBadOptions) {
  const dl::Dataset train = wave(40, 2.0F, 0.0F, 8);
  dl::KernelOptions options;
  options.bandwidths = {-1.0F};
  EXPECT_THROW((void)dl::fit_nadaraya_watson(train, options), std::invalid_argument);
  EXPECT_THROW((void)dl::kernel_method_from_string("svm"), std::invalid_argument);
}
