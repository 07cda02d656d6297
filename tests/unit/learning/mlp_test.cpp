#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "datethin/learning/grid_search.hpp"
#include "datethin/learning/half_mlp.hpp"
#include "datethin/learning/metrics.hpp"
#include "datethin/learning/mlp.hpp"
#include "test_support.hpp"

namespace dl = datethin::learning;
using dl::test::fast_options;
using dl::test::smooth_dataset;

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
  const auto report =
      dl::evaluate(test.outputs, prediction, train.outputs.colwise().mean(), {"y"}, {"cm"});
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
  // Recompute the validation MAE of the kept weights: it must be the best epoch's, not the last
  // one's.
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
  const auto small = dl::grid_preset("thinning-small");
  EXPECT_EQ(small.points().size(), 8U);
  for (const auto& p : small.points())
    EXPECT_NE(std::find(thinning.points().begin(), thinning.points().end(), p),
              thinning.points().end());
  EXPECT_THROW((void)dl::grid_preset("huge"), std::invalid_argument);
}

namespace {

/// Two Adam steps of full-batch training computed from scratch in double with plain Eigen: the
/// reference for the blocked float32 training kernels (layouts, padding, transposes).
std::vector<double> reference_two_steps(const dl::Mlp& start, const Eigen::MatrixXf& x,
                                        const Eigen::MatrixXf& y, const dl::TrainingOptions& o) {
  const auto sizes = start.architecture().layer_sizes();
  const std::size_t layers = sizes.size() - 1;
  std::vector<Eigen::MatrixXd> w(layers);
  std::vector<Eigen::VectorXd> b(layers);
  for (std::size_t l = 0; l < layers; ++l) {
    const float* p = start.parameters().data() + start.weight_offset(l);
    w[l] = Eigen::Map<const Eigen::MatrixXf>(p, sizes[l + 1], sizes[l]).cast<double>();
    b[l] =
        Eigen::Map<const Eigen::VectorXf>(p + sizes[l + 1] * sizes[l], sizes[l + 1]).cast<double>();
  }
  std::vector<Eigen::MatrixXd> mw(layers), vw(layers);
  std::vector<Eigen::VectorXd> mb(layers), vb(layers);
  for (std::size_t l = 0; l < layers; ++l) {
    mw[l] = vw[l] = Eigen::MatrixXd::Zero(w[l].rows(), w[l].cols());
    mb[l] = vb[l] = Eigen::VectorXd::Zero(b[l].size());
  }
  const double n = static_cast<double>(x.cols()) * static_cast<double>(y.rows());
  for (int step = 1; step <= 2; ++step) {
    std::vector<Eigen::MatrixXd> a{x.cast<double>()};
    for (std::size_t l = 0; l < layers; ++l) {
      Eigen::MatrixXd z = (w[l] * a.back()).colwise() + b[l];
      if (l + 1 < layers) z = z.cwiseMax(0.0);
      a.push_back(z);
    }
    Eigen::MatrixXd d = (a.back() - y.cast<double>()).unaryExpr([&](double e) {
      return (e > 0 ? 1.0 : e < 0 ? -1.0 : 0.0) / n;
    });
    const double c1 = 1.0 / (1.0 - std::pow(double(o.adam_beta1), step));
    const double c2 = 1.0 / (1.0 - std::pow(double(o.adam_beta2), step));
    auto adam = [&](auto& param, auto& m, auto& v, const auto& g) {
      m = double(o.adam_beta1) * m + (1.0 - double(o.adam_beta1)) * g;
      v = double(o.adam_beta2) * v + (1.0 - double(o.adam_beta2)) * g.cwiseAbs2();
      param.array() -= double(o.learning_rate) * (m.array() * c1) /
                       ((v.array() * c2).sqrt() + double(o.adam_epsilon));
    };
    for (std::size_t l = layers; l-- > 0;) {
      const Eigen::MatrixXd gw = d * a[l].transpose();
      const Eigen::VectorXd gb = d.rowwise().sum();
      if (l > 0)
        d = ((w[l].transpose() * d).array() * (a[l].array() > 0.0).cast<double>()).matrix();
      adam(w[l], mw[l], vw[l], gw);
      adam(b[l], mb[l], vb[l], gb);
    }
  }
  std::vector<double> flat;
  for (std::size_t l = 0; l < layers; ++l) {
    for (Eigen::Index i = 0; i < w[l].size(); ++i) flat.push_back(w[l].data()[i]);
    for (Eigen::Index i = 0; i < b[l].size(); ++i) flat.push_back(b[l](i));
  }
  return flat;
}

}  // namespace

TEST(LearningMlp, TrainingStepsMatchAPlainDoublePrecisionReference) {
  // (neurons, samples = batch): 16 wide with a batch padded from 13 to 16, 32 wide with a full
  // batch of 32, 10 wide (weight gradient through the generic path), 3 outputs.
  struct Case {
    int inputs, outputs, layers, neurons, samples;
  };
  for (const Case c : {Case{3, 1, 2, 16, 13}, Case{4, 1, 3, 32, 32}, Case{2, 3, 2, 10, 7},
                       Case{4, 2, 2, 24, 40}}) {
    SCOPED_TRACE(::testing::Message()
                 << c.layers << "x" << c.neurons << ", " << c.samples << " samples");
    dl::Rng rng(8);
    dl::Mlp net({c.inputs, c.outputs, c.layers, c.neurons}, dl::Initialisation::he_uniform, rng);
    // Non-zero biases, so their gradient path is exercised from the first step.
    for (std::size_t l = 0; l <= static_cast<std::size_t>(c.layers); ++l) {
      const int out = l < static_cast<std::size_t>(c.layers) ? c.neurons : c.outputs;
      const int in = l == 0 ? c.inputs : c.neurons;
      float* bias = net.mutable_parameters().data() + net.weight_offset(l) + out * in;
      for (int o = 0; o < out; ++o) bias[o] = rng.uniform_float(-0.1F, 0.1F);
    }
    const Eigen::MatrixXf x =
        Eigen::MatrixXf::NullaryExpr(c.inputs, c.samples, [&]() { return rng.uniform_float(); });
    const Eigen::MatrixXf y =
        Eigen::MatrixXf::NullaryExpr(c.outputs, c.samples, [&]() { return rng.uniform_float(); });
    dl::TrainingOptions o;
    o.batch_size = c.samples;  // one full batch per epoch: the visiting order does not matter
    o.max_epochs = 2;
    o.learning_rate = 0.01F;
    const auto expected = reference_two_steps(net, x, y, o);
    dl::Rng train_rng(1);
    (void)dl::train_network(net, x, y, Eigen::MatrixXf(c.inputs, 0), Eigen::MatrixXf(c.outputs, 0),
                            o, train_rng);
    ASSERT_EQ(net.parameters().size(), expected.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < expected.size(); ++i)
      worst = std::max(worst, std::abs(double(net.parameters()[i]) - expected[i]));
    EXPECT_LT(worst, 2e-5) << "largest parameter difference to the reference";
  }
}

TEST(LearningHalfPrecisionMlp, SkippingTheUnitsAReluZeroedChangesNoBit) {
  // The single-sample pass reads only the inputs a ReLU left above zero. The reference here reads
  // every input: each weight rounded to float16 and back, one fused multiply-add per input in
  // ascending order from the bias. Equal to the bit, on networks where about half the units are
  // zero for a given input; it fails when a nonzero unit is left out.
  for (const std::uint64_t seed : {3U, 4U}) {
    dl::Rng rng(seed);
    const dl::Mlp net({4, 1, 9, 64}, dl::Initialisation::he_uniform, rng);
    const dl::HalfPrecisionMlp half(net);
    const auto sizes = net.architecture().layer_sizes();
    dl::MlpWorkspace ws;
    int zeroed = 0;
    int units = 0;
    for (int sample = 0; sample < 20; ++sample) {
      Eigen::VectorXf x(4);
      for (Eigen::Index k = 0; k < 4; ++k) x(k) = rng.uniform_float();
      std::vector<float> in(x.data(), x.data() + 4);
      for (std::size_t l = 1; l < sizes.size(); ++l) {
        const auto inputs = static_cast<std::size_t>(sizes[l - 1]);
        const auto outputs = static_cast<std::size_t>(sizes[l]);
        const float* w = net.parameters().data() + net.weight_offset(l - 1);
        std::vector<float> out(outputs);
        for (std::size_t o = 0; o < outputs; ++o) {
          float acc = w[outputs * inputs + o];
          for (std::size_t i = 0; i < inputs; ++i)
            acc =
                std::fma(static_cast<float>(static_cast<_Float16>(w[o + i * outputs])), in[i], acc);
          const bool hidden = l + 1 < sizes.size();
          out[o] = hidden ? std::max(acc, 0.0F) : acc;
          if (hidden) {
            ++units;
            zeroed += out[o] == 0.0F ? 1 : 0;
          }
        }
        in = out;
      }
      Eigen::VectorXf y(1);
      half.forward(x, y, ws);
      EXPECT_EQ(y(0), in[0]) << "seed " << seed << " sample " << sample;
    }
    EXPECT_GT(zeroed, units / 4) << "the case is only a test when many units are zero";
  }
}

TEST(LearningHalfPrecisionMlp, PredictsLikeTheFloat32NetworkAndKeepsTheTestError) {
  // A trained 4 -> 1 network (thinning-shaped) and the thesis' 21 x 128 at initialisation.
  dl::Rng data_rng(12);
  auto make = [&](Eigen::Index n) {
    dl::Dataset d{{"a", "b", "c", "d"}, {"y"}, Eigen::MatrixXf(n, 4), Eigen::MatrixXf(n, 1)};
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index k = 0; k < 4; ++k) d.inputs(i, k) = data_rng.uniform_float();
      d.outputs(i, 0) = 20.0F + 5.0F * std::sin(3.0F * d.inputs(i, 0)) * d.inputs(i, 1) +
                        3.0F * d.inputs(i, 2) * d.inputs(i, 3);
    }
    return d;
  };
  const dl::Dataset train = make(400), test = make(200);
  auto options = fast_options();
  options.max_epochs = 120;
  const auto trained = dl::train_mlp(train, {5, 64, 0.002F}, options, 3);
  dl::Rng rng(2);
  const dl::Mlp deep({4, 1, 21, 128}, dl::Initialisation::glorot_uniform, rng);
  for (const dl::Mlp* net : {&trained.model.network, &deep}) {
    const dl::HalfPrecisionMlp half(*net);
    EXPECT_EQ(half.architecture(), net->architecture());
    dl::MlpWorkspace ws;
    Eigen::VectorXf y32(1), y16(1);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < test.size(); ++i) {
      const Eigen::VectorXf xn =
          trained.model.input_scaler.transform(test.inputs.row(i)).transpose();
      net->forward(xn, y32, ws);
      half.forward(xn, y16, ws);
      worst = std::max(worst, double(std::abs(y16(0) - y32(0))));
    }
    // Normalised output units (the training range is [0, 1]): float16 weights move it by < 0.1 %.
    EXPECT_LT(worst, 1e-3);
  }
  // The test error (MSAE) is the same to 0.01 percentage points.
  const dl::HalfPrecisionMlp half(trained.model.network);
  dl::MlpWorkspace ws;
  Eigen::MatrixXf predicted(test.size(), 1);
  for (Eigen::Index i = 0; i < test.size(); ++i) {
    const Eigen::VectorXf xn = trained.model.input_scaler.transform(test.inputs.row(i)).transpose();
    Eigen::VectorXf yn(1);
    half.forward(xn, yn, ws);
    predicted.row(i) = trained.model.output_scaler.inverse_transform(yn.transpose());
  }
  const Eigen::RowVectorXf mean = train.outputs.colwise().mean();
  const auto full =
      dl::evaluate(test.outputs, trained.model.predict(test.inputs), mean, {"y"}, {"cm"});
  const auto reduced = dl::evaluate(test.outputs, predicted, mean, {"y"}, {"cm"});
  EXPECT_LT(full.outputs[0].model, 0.3 * full.outputs[0].trivial);  // the network did learn
  EXPECT_NEAR(reduced.outputs[0].model, full.outputs[0].model, 1e-4);
  // A weight outside float16's range is refused, not turned into infinity.
  dl::Mlp huge = trained.model.network;
  huge.mutable_parameters()[0] = 1e6F;
  EXPECT_THROW(dl::HalfPrecisionMlp{huge}, std::invalid_argument);
}
