#pragma once
// Multilayer perceptron: ReLU hidden layers, linear output, MAE loss, Adam, mini-batches, early
// stopping. Hand-written forward/backward in float32 (blocked AVX2/FMA products,
// src/dense_kernels.hpp); all buffers are allocated once per training run.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "datethin/learning/aligned.hpp"
#include "datethin/learning/dataset.hpp"
#include "datethin/learning/normalization.hpp"
#include "datethin/learning/random.hpp"

namespace datethin::learning {

struct MlpArchitecture {
  int inputs = 0;
  int outputs = 0;
  int hidden_layers = 0;  ///< number of hidden layers, each `neurons` wide
  int neurons = 0;

  /// [inputs, neurons x hidden_layers, outputs]
  [[nodiscard]] std::vector<int> layer_sizes() const;
  /// Weights plus biases.
  [[nodiscard]] std::size_t parameter_count() const;
  /// Throws std::invalid_argument when a size is not positive.
  void validate() const;
  friend bool operator==(const MlpArchitecture&, const MlpArchitecture&) = default;
};

enum class Initialisation {
  glorot_uniform,  ///< U(-a, a), a = sqrt(6 / (fan_in + fan_out)); the default, trains 21-layer
                   ///< ReLU nets
  he_uniform,      ///< U(-a, a), a = sqrt(6 / fan_in)
};

struct TrainingOptions {
  float learning_rate = 1e-3F;
  int batch_size = 32;
  int max_epochs = 1000;
  /// Stop when the validation MAE has not improved for this many epochs; the best weights are
  /// restored.
  int patience = 50;
  /// Share of the training data held out for early stopping and model selection.
  float validation_fraction = 0.2F;
  float adam_beta1 = 0.9F;
  float adam_beta2 = 0.999F;
  /// Added outside the square root: w -= lr * m_hat / (sqrt(v_hat) + epsilon). Keras' default
  /// value.
  float adam_epsilon = 1e-7F;
  Initialisation initialisation = Initialisation::glorot_uniform;
};

struct TrainingHistory {
  std::vector<float> training_mae;  ///< per epoch, normalised output units, mean over batches
  std::vector<float>
      validation_mae;  ///< per epoch, normalised output units (empty without validation)
  int epochs_run = 0;
  int best_epoch = 0;  ///< 1-based epoch whose weights were kept
  float best_validation_mae = 0.0F;
  bool stopped_early = false;
  double seconds = 0.0;
};

/// Buffers for allocation-free single-sample inference (aligned, see aligned.hpp).
struct MlpWorkspace {
  AlignedFloats ping;
  AlignedFloats pong;
  std::vector<int> active;  ///< indices of the nonzero inputs of the layer being computed
};

/// The network on normalised data. Parameters live in one flat float vector, per layer the weight
/// matrix (out x in, column-major) then the bias, so Adam and "keep best weights" are single loops.
class Mlp {
 public:
  Mlp() = default;
  /// Glorot/He-initialised weights drawn from `rng`, zero biases.
  Mlp(const MlpArchitecture& architecture, Initialisation initialisation, Rng& rng);
  /// Wraps existing parameters (e.g. loaded from a model file); throws on a size mismatch.
  Mlp(const MlpArchitecture& architecture, AlignedFloats parameters);

  [[nodiscard]] const MlpArchitecture& architecture() const noexcept { return architecture_; }
  [[nodiscard]] const AlignedFloats& parameters() const noexcept { return parameters_; }
  [[nodiscard]] AlignedFloats& mutable_parameters() noexcept { return parameters_; }

  /// One sample, no allocation once `workspace` has grown to the layer width. Gives exactly the
  /// same floats as the batch forward for that sample only up to rounding (different kernels).
  void forward(Eigen::Ref<const Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> y,
               MlpWorkspace& workspace) const;
  /// Many samples, one per column (features x samples).
  [[nodiscard]] Eigen::MatrixXf forward(const Eigen::MatrixXf& columns) const;

  /// Offset of layer `l`'s weights (l = 0 is the first hidden layer) in parameters().
  [[nodiscard]] std::size_t weight_offset(std::size_t layer) const { return offsets_.at(layer); }

 private:
  void build_offsets();
  MlpArchitecture architecture_{};
  std::vector<int> sizes_;
  std::vector<std::size_t> offsets_;
  AlignedFloats parameters_;
};

/// Called after every epoch with (epoch, training MAE, validation MAE); return false to stop.
using EpochCallback = std::function<bool(int epoch, float training_mae, float validation_mae)>;

/// Trains `network` in place on normalised data, one sample per column. An empty validation set
/// disables early stopping (all epochs run, the last weights are kept).
TrainingHistory train_network(Mlp& network, const Eigen::MatrixXf& train_x,
                              const Eigen::MatrixXf& train_y, const Eigen::MatrixXf& validation_x,
                              const Eigen::MatrixXf& validation_y, const TrainingOptions& options,
                              Rng& rng, const EpochCallback& on_epoch = {});

/// An MLP with the normalisation it was trained with: maps raw task parameters to raw meta
/// parameters.
struct MlpRegressor {
  MinMaxScaler input_scaler;
  MinMaxScaler output_scaler;
  Mlp network;

  /// One sample (raw units).
  [[nodiscard]] Eigen::RowVectorXf predict(const Eigen::RowVectorXf& x) const;
  /// Many samples, one per row (raw units).
  [[nodiscard]] Eigen::MatrixXf predict(const Eigen::MatrixXf& rows) const;
};

struct Hyperparameters {
  int hidden_layers = 0;
  int neurons = 0;
  float learning_rate = 0.0F;
  friend bool operator==(const Hyperparameters&, const Hyperparameters&) = default;
};

/// Indices of the training part and the validation part of a dataset.
struct ValidationSplit {
  std::vector<Eigen::Index> training;
  std::vector<Eigen::Index> validation;
};
/// Random split drawn from `seed`; at least one sample stays in training.
[[nodiscard]] ValidationSplit split_for_validation(Eigen::Index samples, float validation_fraction,
                                                   std::uint64_t seed);

struct MlpTrainingResult {
  MlpRegressor model;
  TrainingHistory history;
  ValidationSplit split;
};

/// Fits the min-max scalers on `train` (all of it: the test set never reaches this function),
/// splits off the validation part, initialises from `seed` and trains. Same inputs and seed ->
/// identical weights.
[[nodiscard]] MlpTrainingResult train_mlp(const Dataset& train,
                                          const Hyperparameters& hyperparameters,
                                          const TrainingOptions& options, std::uint64_t seed,
                                          const EpochCallback& on_epoch = {});

/// Like train_mlp, with an explicit split and initialisation seed (grid search shares one split).
[[nodiscard]] MlpTrainingResult train_mlp(const Dataset& train, const ValidationSplit& split,
                                          const Hyperparameters& hyperparameters,
                                          const TrainingOptions& options, std::uint64_t init_seed,
                                          const EpochCallback& on_epoch = {});

}  // namespace datethin::learning
