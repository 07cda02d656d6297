// Sanity experiment: does the deep (21 x 128) ReLU net train with Glorot init, Adam and early
// stopping, and how does it compare with kernel ridge and the trivial predictor? Synthetic data
// only. Run: build/bin/learning_synthetic_fit [hidden_layers neurons learning_rate]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "datethin/learning/kernel_regression.hpp"
#include "datethin/learning/metrics.hpp"
#include "datethin/learning/mlp.hpp"

namespace dl = datethin::learning;

namespace {

/// Thinning-shaped tuples: FL, LS, WS, AS -> L (cm), smooth with a little label noise.
dl::Dataset make(Eigen::Index n, std::uint64_t seed) {
  dl::Rng rng(seed);
  dl::Dataset d{{"FL", "LS", "WS", "AS"}, {"L"}, Eigen::MatrixXf(n, 4), Eigen::MatrixXf(n, 1)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const float fl = rng.uniform_float(40.0F, 80.0F), ls = rng.uniform_float(30.0F, 60.0F);
    const float ws = rng.uniform_float(10.0F, 30.0F), as = rng.uniform_float(-40.0F, 40.0F);
    d.inputs.row(i) << fl, ls, ws, as;
    d.outputs(i, 0) = 0.45F * ls * std::cos(as * 0.01745F * 0.5F) + 0.05F * fl + 0.1F * ws +
                      0.3F * static_cast<float>(rng.normal());
  }
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  const int layers = argc > 1 ? std::atoi(argv[1]) : 21;
  const int neurons = argc > 2 ? std::atoi(argv[2]) : 128;
  const float lr = argc > 3 ? std::strtof(argv[3], nullptr) : 1e-3F;
  const dl::Dataset train = make(800, 1), test = make(200, 2);
  const Eigen::RowVectorXf mean = train.outputs.colwise().mean();

  dl::TrainingOptions options;
  const auto t0 = std::chrono::steady_clock::now();
  const auto mlp = dl::train_mlp(train, {layers, neurons, lr}, options, 1);
  const double mlp_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto mlp_report =
      dl::evaluate(test.outputs, mlp.model.predict(test.inputs), mean, {"L"}, {"cm"});

  const auto t1 = std::chrono::steady_clock::now();
  const auto krr = dl::fit_kernel_ridge(train);
  const double krr_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  const auto krr_report = dl::evaluate(test.outputs, krr.predict(test.inputs), mean, {"L"}, {"cm"});
  const auto nw = dl::fit_nadaraya_watson(train);
  const auto nw_report = dl::evaluate(test.outputs, nw.predict(test.inputs), mean, {"L"}, {"cm"});

  std::printf("MLP %dx%d lr %g: epochs %d (best %d, early stop %s), %.1f s, %.3f s/epoch\n", layers,
              neurons, static_cast<double>(lr), mlp.history.epochs_run, mlp.history.best_epoch,
              mlp.history.stopped_early ? "yes" : "no", mlp_s, mlp_s / mlp.history.epochs_run);
  std::printf(
      "  MSAE_L: MLP %.4f | kernel ridge %.4f (h %.3f, ridge %g, %.1f s) | Nadaraya-Watson %.4f (h "
      "%.3f) | trivial %.4f\n",
      mlp_report.outputs[0].model, krr_report.outputs[0].model, static_cast<double>(krr.bandwidth),
      static_cast<double>(krr.ridge), krr_s, nw_report.outputs[0].model,
      static_cast<double>(nw.bandwidth), mlp_report.outputs[0].trivial);
  return 0;
}
