#include <gtest/gtest.h>

#include <cmath>

#include "datethin/learning/grid_search.hpp"
#include "datethin/learning/metrics.hpp"
#include "datethin/learning/mlp.hpp"
#include "test_support.hpp"

namespace dl = datethin::learning;
using dl::test::smooth_dataset;

namespace {

dl::TrainingOptions fast_options() {
  dl::TrainingOptions o;
  o.max_epochs = 200;
  o.patience = 40;
  return o;
}

}  // namespace

TEST(LearningRng, SameSeedSameStreamAndUniformInRange) {
  dl::Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    differs |= x != c.next_u64();
    const float u = a.uniform_float();
    b.uniform_float();
    c.uniform_float();
    EXPECT_GE(u, 0.0F);
    EXPECT_LT(u, 1.0F);
  }
  EXPECT_TRUE(differs);
  EXPECT_NE(dl::derive_seed(1, 0), dl::derive_seed(1, 1));
}

TEST(LearningMlpArchitecture, CountsParameters) {
  const dl::MlpArchitecture a{4, 1, 21, 128};
  EXPECT_EQ(a.layer_sizes().size(), 23U);
  // 4->128, 20 x 128->128, 128->1
  EXPECT_EQ(a.parameter_count(), 128U * 5U + 20U * 128U * 129U + 129U);
  EXPECT_THROW((dl::MlpArchitecture{4, 1, 0, 8}.validate()), std::invalid_argument);
}

TEST(LearningMlp, GlorotInitialisationHasZeroBiasesAndBoundedWeights) {
  dl::Rng rng(3);
  const dl::Mlp net({4, 2, 2, 16}, dl::Initialisation::glorot_uniform, rng);
  const auto& p = net.parameters();
  const float limit0 = std::sqrt(6.0F / (4.0F + 16.0F));
  for (std::size_t i = 0; i < 16U * 4U; ++i) EXPECT_LE(std::abs(p[i]), limit0);
  for (std::size_t i = 16U * 4U; i < 16U * 5U; ++i) EXPECT_EQ(p[i], 0.0F);
}

TEST(LearningMlp, SingleSampleForwardMatchesBatchForward) {
  dl::Rng rng(5);
  const dl::Mlp net({3, 2, 3, 10}, dl::Initialisation::he_uniform, rng);
  Eigen::MatrixXf x = Eigen::MatrixXf::Random(3, 7);
  const Eigen::MatrixXf batch = net.forward(x);
  dl::MlpWorkspace ws;
  Eigen::VectorXf y(2);
  for (Eigen::Index i = 0; i < 7; ++i) {
    net.forward(x.col(i), y, ws);
    EXPECT_NEAR(y(0), batch(0, i), 1e-5F);
    EXPECT_NEAR(y(1), batch(1, i), 1e-5F);
  }
}

TEST(LearningMlp, LearnsASmoothFunctionFarBelowTheTrivialPredictor) {
  const dl::Dataset train = smooth_dataset(600, 1);
  const dl::Dataset test = smooth_dataset(200, 2);
  const auto result = dl::train_mlp(train, {2, 32, 0.01F}, fast_options(), 7);
  const Eigen::MatrixXf prediction = result.model.predict(test.inputs);
  const auto report = dl::evaluate(test.outputs, prediction, train.outputs.colwise().mean(), {"y"}, {"cm"});
  ASSERT_EQ(report.outputs.size(), 1U);
  const auto& e = report.outputs[0];
  EXPECT_EQ(e.measure, dl::ErrorMeasure::msae);
  EXPECT_LT(e.model, 0.25 * e.trivial) << "model " << e.model << " trivial " << e.trivial;
  EXPECT_LT(e.model, 0.03);
}

TEST(LearningMlp, SameSeedGivesBitIdenticalWeightsOtherSeedDoesNot) {
  const dl::Dataset train = smooth_dataset(200, 11);
  auto options = fast_options();
  options.max_epochs = 30;
  const auto a = dl::train_mlp(train, {3, 16, 0.005F}, options, 99);
  const auto b = dl::train_mlp(train, {3, 16, 0.005F}, options, 99);
  const auto c = dl::train_mlp(train, {3, 16, 0.005F}, options, 100);
  EXPECT_EQ(a.model.network.parameters(), b.model.network.parameters());
  EXPECT_EQ(a.history.validation_mae, b.history.validation_mae);
  EXPECT_NE(a.model.network.parameters(), c.model.network.parameters());
}

TEST(LearningMlp, NormalisationIsFittedOnTheTrainingSetOnly) {
  dl::Dataset train = smooth_dataset(100, 21);
  const auto result = dl::train_mlp(train, {1, 8, 0.01F}, fast_options(), 1);
  const Eigen::RowVectorXf min = train.inputs.colwise().minCoeff();
  const Eigen::RowVectorXf max = train.inputs.colwise().maxCoeff();
  EXPECT_EQ(result.model.input_scaler.min, min);
  EXPECT_EQ(result.model.input_scaler.max, max);
  EXPECT_EQ(result.model.output_scaler.min(0), train.outputs.minCoeff());
  EXPECT_EQ(result.model.output_scaler.max(0), train.outputs.maxCoeff());
  // The validation split is part of the training data and lies inside the fitted range.
  EXPECT_EQ(result.split.training.size() + result.split.validation.size(), 100U);
  EXPECT_EQ(result.split.validation.size(), 20U);
}

TEST(LearningMlp, EarlyStoppingRestoresTheBestWeights) {
  // Few noisy samples and a large net at a high rate: validation error rises after a while.
  const dl::Dataset train = smooth_dataset(60, 31, 0.3F);
  dl::TrainingOptions options;
  options.max_epochs = 400;
  options.patience = 15;
  options.batch_size = 8;
  const auto r = dl::train_mlp(train, {3, 64, 0.01F}, options, 5);
  ASSERT_TRUE(r.history.stopped_early);
  ASSERT_LT(r.history.best_epoch, r.history.epochs_run);
  EXPECT_EQ(r.history.epochs_run - r.history.best_epoch, options.patience);
  EXPECT_GT(r.history.validation_mae.back(), r.history.best_validation_mae);
  // Recompute the validation MAE of the kept weights: it must be the best epoch's, not the last one's.
  const dl::Dataset validation = train.subset(r.split.validation);
  const Eigen::MatrixXf xn = r.model.input_scaler.transform(validation.inputs).transpose();
  const Eigen::MatrixXf yn = r.model.output_scaler.transform(validation.outputs).transpose();
  const float mae = (r.model.network.forward(xn) - yn).cwiseAbs().mean();
  EXPECT_NEAR(mae, r.history.best_validation_mae, 1e-5F);
  EXPECT_LT(mae, r.history.validation_mae.back());
}

TEST(LearningMlp, AdamReachesTheKnownOptimumOfAConstantTarget) {
  // With a constant target every output weight path can reach zero MAE: the optimum is known (0).
  dl::Dataset d = smooth_dataset(128, 41);
  d.outputs.setConstant(3.0F);
  d.outputs(0, 0) = 3.5F;  // a non-degenerate output range; the median (3.0) stays the L1 optimum
  dl::TrainingOptions options;
  options.max_epochs = 300;
  options.validation_fraction = 0.0F;
  const auto r = dl::train_mlp(d, {1, 8, 0.01F}, options, 3);
  const Eigen::MatrixXf p = r.model.predict(d.inputs);
  EXPECT_NEAR(p(5, 0), 3.0F, 0.02F);
  EXPECT_LT(r.history.training_mae.back(), 0.02F);
}

TEST(LearningGridSearch, PresetsMatchTheThesisGrids) {
  const auto throwing = dl::grid_preset("throwing");
  EXPECT_EQ(throwing.hidden_layers, (std::vector<int>{3, 5, 7, 8}));
  EXPECT_EQ(throwing.neurons, (std::vector<int>{10, 20, 32, 64}));
  const auto thinning = dl::grid_preset("thinning");
  EXPECT_EQ(thinning.hidden_layers, (std::vector<int>{9, 17, 21, 33}));
  EXPECT_EQ(thinning.neurons, (std::vector<int>{16, 32, 64, 128}));
  EXPECT_EQ(thinning.learning_rates, (std::vector<float>{1e-3F, 5e-4F}));
  EXPECT_EQ(thinning.points().size(), 32U);
  EXPECT_THROW((void)dl::grid_preset("huge"), std::invalid_argument);
}

TEST(LearningGridSearch, ResultDoesNotDependOnThreadCountAndReportsEveryConfiguration) {
  const dl::Dataset train = smooth_dataset(160, 51);
  auto options = fast_options();
  options.max_epochs = 40;
  const auto grid = dl::grid_preset("quick");
  std::vector<std::size_t> seen;
  const auto one = dl::grid_search(train, grid, options, 17, 1, [&](const dl::GridProgress& p) {
    seen.push_back(p.index);
    EXPECT_EQ(p.total, grid.points().size());
    EXPECT_EQ(p.completed, seen.size());
  });
  const auto two = dl::grid_search(train, grid, options, 17, 2);
  EXPECT_EQ(seen.size(), grid.points().size());
  EXPECT_EQ(one.best_index, two.best_index);
  ASSERT_EQ(one.results.size(), two.results.size());
  for (std::size_t i = 0; i < one.results.size(); ++i) {
    EXPECT_EQ(one.results[i].history.validation_mae, two.results[i].history.validation_mae);
    EXPECT_EQ(one.results[i].hyperparameters, grid.points()[i]);
  }
  EXPECT_EQ(one.best.model.network.parameters(), two.best.model.network.parameters());
  for (const auto& r : one.results) EXPECT_GE(r.history.best_validation_mae, one.results[one.best_index].history.best_validation_mae);
}
