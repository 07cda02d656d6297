#include "datethin/learning/mlp.hpp"

#include "dense_kernels.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace datethin::learning {
namespace {

using MatrixMap = Eigen::Map<Eigen::MatrixXf>;
using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXf>;
using VectorMap = Eigen::Map<Eigen::VectorXf>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;

Eigen::MatrixXf gather_columns(const Eigen::MatrixXf& rows,
                               const std::vector<Eigen::Index>& indices) {
  Eigen::MatrixXf columns(rows.cols(), static_cast<Eigen::Index>(indices.size()));
  for (std::size_t i = 0; i < indices.size(); ++i)
    columns.col(static_cast<Eigen::Index>(i)) = rows.row(indices[i]).transpose();
  return columns;
}

}  // namespace

std::vector<int> MlpArchitecture::layer_sizes() const {
  std::vector<int> sizes;
  sizes.reserve(static_cast<std::size_t>(hidden_layers) + 2U);
  sizes.push_back(inputs);
  for (int i = 0; i < hidden_layers; ++i) sizes.push_back(neurons);
  sizes.push_back(outputs);
  return sizes;
}

std::size_t MlpArchitecture::parameter_count() const {
  const auto sizes = layer_sizes();
  std::size_t count = 0;
  for (std::size_t l = 1; l < sizes.size(); ++l)
    count += static_cast<std::size_t>(sizes[l]) * static_cast<std::size_t>(sizes[l - 1] + 1);
  return count;
}

void MlpArchitecture::validate() const {
  if (inputs <= 0 || outputs <= 0 || hidden_layers <= 0 || neurons <= 0)
    throw std::invalid_argument("MLP architecture needs positive sizes (inputs " +
                                std::to_string(inputs) + ", outputs " + std::to_string(outputs) +
                                ", hidden layers " + std::to_string(hidden_layers) + ", neurons " +
                                std::to_string(neurons) + ")");
}

void Mlp::build_offsets() {
  architecture_.validate();
  sizes_ = architecture_.layer_sizes();
  offsets_.clear();
  std::size_t offset = 0;
  for (std::size_t l = 1; l < sizes_.size(); ++l) {
    offsets_.push_back(offset);
    offset += static_cast<std::size_t>(sizes_[l]) * static_cast<std::size_t>(sizes_[l - 1] + 1);
  }
}

Mlp::Mlp(const MlpArchitecture& architecture, Initialisation initialisation, Rng& rng)
    : architecture_(architecture) {
  build_offsets();
  parameters_.assign(architecture_.parameter_count(), 0.0F);  // biases stay zero
  for (std::size_t l = 1; l < sizes_.size(); ++l) {
    const auto fan_in = static_cast<float>(sizes_[l - 1]);
    const auto fan_out = static_cast<float>(sizes_[l]);
    const float limit = initialisation == Initialisation::glorot_uniform
                            ? std::sqrt(6.0F / (fan_in + fan_out))
                            : std::sqrt(6.0F / fan_in);
    const std::size_t count =
        static_cast<std::size_t>(sizes_[l]) * static_cast<std::size_t>(sizes_[l - 1]);
    float* w = parameters_.data() + offsets_[l - 1];
    for (std::size_t i = 0; i < count; ++i) w[i] = rng.uniform_float(-limit, limit);
  }
}

Mlp::Mlp(const MlpArchitecture& architecture, AlignedFloats parameters)
    : architecture_(architecture), parameters_(std::move(parameters)) {
  build_offsets();
  if (parameters_.size() != architecture_.parameter_count())
    throw std::invalid_argument("MLP parameters: expected " +
                                std::to_string(architecture_.parameter_count()) + " floats, got " +
                                std::to_string(parameters_.size()));
}

void Mlp::forward(Eigen::Ref<const Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> y,
                  MlpWorkspace& workspace) const {
  if (x.size() != architecture_.inputs || y.size() != architecture_.outputs)
    throw std::invalid_argument("Mlp::forward: input or output size mismatch");
  const auto width = static_cast<std::size_t>(
      std::max({architecture_.neurons, architecture_.inputs, architecture_.outputs}));
  if (workspace.ping.size() < width) workspace.ping.resize(width);
  if (workspace.pong.size() < width) workspace.pong.resize(width);
  float* in = workspace.ping.data();
  float* out = workspace.pong.data();
  VectorMap(in, x.size()) = x;  // aligned copy: the products below round the same on every call
  const std::size_t layers = sizes_.size() - 1;
  for (std::size_t l = 0; l < layers; ++l) {
    const Eigen::Index n_in = sizes_[l];
    const Eigen::Index n_out = sizes_[l + 1];
    const float* p = parameters_.data() + offsets_[l];
    const ConstMatrixMap w(p, n_out, n_in);
    const ConstVectorMap b(p + n_out * n_in, n_out);
    VectorMap o(out, n_out);
    o.noalias() = w * ConstVectorMap(in, n_in);
    o += b;
    if (l + 1 < layers) o = o.cwiseMax(0.0F);
    std::swap(in, out);
  }
  y = ConstVectorMap(in, architecture_.outputs);
}

Eigen::MatrixXf Mlp::forward(const Eigen::MatrixXf& columns) const {
  if (columns.rows() != architecture_.inputs)
    throw std::invalid_argument("Mlp::forward: input size mismatch");
  const Eigen::Index n = columns.cols();
  const auto width = static_cast<std::size_t>(
      std::max({architecture_.neurons, architecture_.inputs, architecture_.outputs}));
  AlignedFloats ping(width * static_cast<std::size_t>(n)),
      pong(width * static_cast<std::size_t>(n));
  float* in = ping.data();
  float* out = pong.data();
  MatrixMap(in, columns.rows(), n) = columns;
  const std::size_t layers = sizes_.size() - 1;
  for (std::size_t l = 0; l < layers; ++l) {
    const Eigen::Index n_in = sizes_[l];
    const Eigen::Index n_out = sizes_[l + 1];
    const float* p = parameters_.data() + offsets_[l];
    const ConstMatrixMap w(p, n_out, n_in);
    const ConstVectorMap b(p + n_out * n_in, n_out);
    MatrixMap z(out, n_out, n);
    z.noalias() = w * ConstMatrixMap(in, n_in, n);
    z.colwise() += b;
    if (l + 1 < layers) z = z.cwiseMax(0.0F);
    std::swap(in, out);
  }
  return ConstMatrixMap(in, architecture_.outputs, n);
}

namespace {

/// Everything one training run needs, allocated once. The batch is stored "samples down": layer l's
/// activations are a (padded batch x width) column-major block, so a feature's values over the
/// batch are contiguous. With that layout the forward product (A W^T) and the delta product (D W)
/// both read the weights in their stored (out x in, column-major) order, and only the small delta
/// block is transposed for the weight gradient (D^T A). The batch is padded to a multiple of 8 with
/// zero deltas, so a short last batch runs the same kernels and the padding contributes nothing.
class Trainer {
 public:
  Trainer(Mlp& network, const TrainingOptions& options)
      : net_(network), options_(options), sizes_(network.architecture().layer_sizes()) {
    batch_ = options.batch_size;
    padded_ = (batch_ + 7) / 8 * 8;
    const auto rows = static_cast<std::size_t>(padded_);
    activations_.reserve(sizes_.size());
    for (const int s : sizes_) activations_.emplace_back(static_cast<std::size_t>(s) * rows, 0.0F);
    widest_ = *std::max_element(sizes_.begin(), sizes_.end());
    delta_a_.assign(static_cast<std::size_t>(widest_) * rows, 0.0F);
    delta_b_.assign(static_cast<std::size_t>(widest_) * rows, 0.0F);
    delta_t_.assign(static_cast<std::size_t>(widest_) * rows, 0.0F);
    target_.assign(static_cast<std::size_t>(sizes_.back()) * rows, 0.0F);
    const std::size_t n = network.parameters().size();
    gradient_.assign(n, 0.0F);
    first_moment_.assign(n, 0.0F);
    second_moment_.assign(n, 0.0F);
    for (std::size_t l = 0; l + 1 < sizes_.size(); ++l)
      offsets_.push_back(network.weight_offset(l));
  }

  /// Puts sample `x -> y` into batch row j.
  void set_sample(Eigen::Index j, const Eigen::Ref<const Eigen::VectorXf>& x,
                  const Eigen::Ref<const Eigen::VectorXf>& y) {
    float* in = activations_.front().data();
    for (Eigen::Index i = 0; i < x.size(); ++i) in[j + i * padded_] = x(i);
    for (Eigen::Index o = 0; o < y.size(); ++o)
      target_[static_cast<std::size_t>(j + o * padded_)] = y(o);
  }

  /// Zeroes the input rows from `count` on (their deltas are zero; this keeps them finite).
  void clear_rows_from(Eigen::Index count) {
    float* in = activations_.front().data();
    for (Eigen::Index i = 0; i < sizes_.front(); ++i)
      for (Eigen::Index j = count; j < padded_; ++j) in[j + i * padded_] = 0.0F;
  }

  /// Forward pass of the batch; returns the sum of |error| over the first `count` rows.
  float forward(Eigen::Index count) {
    const std::size_t layers = sizes_.size() - 1;
    const float* params = net_.parameters().data();
    const int rows = static_cast<int>(padded_);
    for (std::size_t l = 0; l < layers; ++l) {
      const int n_in = sizes_[l];
      const int n_out = sizes_[l + 1];
      // W(o, i) at o + i * n_out is B(k = i, n = o); the bias initialises column o.
      const kernels::Product p{
          .M = rows,
          .N = n_out,
          .K = n_in,
          .A = activations_[l].data(),
          .lda = rows,
          .B = params + offsets_[l],
          .b_k = n_out,
          .b_n = 1,
          .C = activations_[l + 1].data(),
          .ldc = rows,
          .init = params + offsets_[l] +
                  static_cast<std::size_t>(n_out) * static_cast<std::size_t>(n_in)};
      if (l + 1 < layers) {
        kernels::multiply(kernels::Epilogue::relu, p);
      } else {
        kernels::multiply(kernels::Epilogue::store, p);
      }
    }
    const float* out = activations_.back().data();
    float sum = 0.0F;
    for (Eigen::Index o = 0; o < sizes_.back(); ++o)
      for (Eigen::Index j = 0; j < count; ++j)
        sum += std::abs(out[j + o * padded_] - target_[static_cast<std::size_t>(j + o * padded_)]);
    return sum;
  }

  /// Backward pass for the batch in the first `count` rows, then one Adam step.
  void backward_and_step(Eigen::Index count) {
    const std::size_t layers = sizes_.size() - 1;
    const float* params = net_.parameters().data();
    const int n_outputs = sizes_.back();
    const int rows = static_cast<int>(padded_);
    // d(mean |e|)/d y_hat = sign(e) / (batch * outputs); sign(0) = 0; padding rows get 0.
    const float inv = 1.0F / static_cast<float>(count * n_outputs);
    float* delta = delta_a_.data();
    float* next = delta_b_.data();
    {
      const float* out = activations_.back().data();
      for (Eigen::Index o = 0; o < n_outputs; ++o) {
        for (Eigen::Index j = 0; j < padded_; ++j) {
          const std::size_t at = static_cast<std::size_t>(j + o * padded_);
          const float e = out[at] - target_[at];
          delta[at] = j < count ? (e > 0.0F ? inv : e < 0.0F ? -inv : 0.0F) : 0.0F;
        }
      }
    }
    for (std::size_t l = layers; l-- > 0;) {
      const int n_in = sizes_[l];
      const int n_out = sizes_[l + 1];
      const std::size_t off = offsets_[l];
      const float* a_in = activations_[l].data();
      float* gw = gradient_.data() + off;
      float* gb = gw + static_cast<std::size_t>(n_out) * static_cast<std::size_t>(n_in);
      // The delta block transposed to (out x batch): the weight gradient's left operand, and the
      // bias gradient (row sums) becomes a vector sum over the batch columns.
      float* dt = delta_t_.data();
      kernels::transpose(delta, rows, n_out, dt);
      std::fill(gb, gb + n_out, 0.0F);
      for (int j = 0; j < rows; ++j) {
        const float* col = dt + static_cast<std::ptrdiff_t>(j) * n_out;
        for (int o = 0; o < n_out; ++o) gb[o] += col[o];
      }
      if (kernels::supports_rows(n_out)) {
        // gW(o, i) = sum_j D(j, o) A(j, i).
        // A(j, i) at j + i * rows is B(k = j, n = i).
        const kernels::Product p{.M = n_out,
                                 .N = n_in,
                                 .K = rows,
                                 .A = dt,
                                 .lda = n_out,
                                 .B = a_in,
                                 .b_k = 1,
                                 .b_n = rows,
                                 .C = gw,
                                 .ldc = n_out};
        kernels::multiply(kernels::Epilogue::store, p);
      } else {
        MatrixMap(gw, n_out, n_in).noalias() =
            ConstMatrixMap(delta, rows, n_out).transpose() * ConstMatrixMap(a_in, rows, n_in);
      }
      if (l > 0) {
        // dA(j, i) = sum_o D(j, o) W(o, i), passed where the activation was positive (ReLU).
        // W(o, i) at o + i * n_out is B(k = o, n = i).
        const kernels::Product p{.M = rows,
                                 .N = n_in,
                                 .K = n_out,
                                 .A = delta,
                                 .lda = rows,
                                 .B = params + off,
                                 .b_k = 1,
                                 .b_n = n_out,
                                 .C = next,
                                 .ldc = rows,
                                 .mask = a_in};
        kernels::multiply(kernels::Epilogue::mask_pos, p);
        std::swap(delta, next);
      }
    }
    adam_step();
  }

  void adam_step() {
    ++step_;
    const float b1 = options_.adam_beta1;
    const float b2 = options_.adam_beta2;
    const auto t = static_cast<double>(step_);
    const auto c1 = static_cast<float>(1.0 / (1.0 - std::pow(static_cast<double>(b1), t)));
    const auto c2 = static_cast<float>(1.0 / (1.0 - std::pow(static_cast<double>(b2), t)));
    const float lr = options_.learning_rate;
    const float eps = options_.adam_epsilon;
    kernels::adam_update({.b1 = b1, .b2 = b2, .c1 = c1, .c2 = c2, .lr = lr, .eps = eps},
                         gradient_.size(), gradient_.data(), first_moment_.data(),
                         second_moment_.data(), net_.mutable_parameters().data());
  }

 private:
  Mlp& net_;
  TrainingOptions options_;
  std::vector<int> sizes_;
  std::vector<std::size_t> offsets_;
  Eigen::Index batch_ = 0;
  Eigen::Index padded_ = 0;  ///< batch rounded up to a multiple of 8
  int widest_ = 0;
  std::vector<AlignedFloats> activations_;
  AlignedFloats delta_a_, delta_b_, delta_t_, target_;
  AlignedFloats gradient_, first_moment_, second_moment_;
  long step_ = 0;
};

}  // namespace

TrainingHistory train_network(Mlp& network, const Eigen::MatrixXf& train_x,
                              const Eigen::MatrixXf& train_y, const Eigen::MatrixXf& validation_x,
                              const Eigen::MatrixXf& validation_y, const TrainingOptions& options,
                              Rng& rng, const EpochCallback& on_epoch) {
  const auto& arch = network.architecture();
  if (train_x.rows() != arch.inputs || train_y.rows() != arch.outputs ||
      train_x.cols() != train_y.cols())
    throw std::invalid_argument("train_network: training data does not match the architecture");
  if (validation_x.cols() != validation_y.cols() ||
      (validation_x.cols() > 0 &&
       (validation_x.rows() != arch.inputs || validation_y.rows() != arch.outputs)))
    throw std::invalid_argument("train_network: validation data does not match the architecture");
  if (train_x.cols() == 0) throw std::invalid_argument("train_network: no training samples");
  if (options.batch_size <= 0 || options.max_epochs <= 0 || options.learning_rate <= 0.0F)
    throw std::invalid_argument(
        "train_network: batch size, epochs and learning rate must be positive");

  const auto start = std::chrono::steady_clock::now();
  Trainer trainer(network, options);
  const Eigen::Index n = train_x.cols();
  const Eigen::Index batch = options.batch_size;
  const Eigen::Index n_val = validation_x.cols();
  const bool early_stopping = n_val > 0;
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;

  TrainingHistory history;
  history.best_validation_mae = std::numeric_limits<float>::infinity();
  AlignedFloats best_parameters = network.parameters();
  const auto outputs = static_cast<float>(arch.outputs);

  for (int epoch = 1; epoch <= options.max_epochs; ++epoch) {
    rng.shuffle(order);
    float error_sum = 0.0F;
    for (Eigen::Index first = 0; first < n; first += batch) {
      const Eigen::Index count = std::min(batch, n - first);
      for (Eigen::Index j = 0; j < count; ++j) {
        const Eigen::Index src = order[static_cast<std::size_t>(first + j)];
        trainer.set_sample(j, train_x.col(src), train_y.col(src));
      }
      trainer.clear_rows_from(count);
      error_sum += trainer.forward(count);
      trainer.backward_and_step(count);
    }
    const float training_mae = error_sum / (static_cast<float>(n) * outputs);
    history.training_mae.push_back(training_mae);
    history.epochs_run = epoch;

    float validation_mae = training_mae;
    if (early_stopping) {
      float sum = 0.0F;
      for (Eigen::Index first = 0; first < n_val; first += batch) {
        const Eigen::Index count = std::min(batch, n_val - first);
        for (Eigen::Index j = 0; j < count; ++j)
          trainer.set_sample(j, validation_x.col(first + j), validation_y.col(first + j));
        trainer.clear_rows_from(count);
        sum += trainer.forward(count);
      }
      validation_mae = sum / (static_cast<float>(n_val) * outputs);
      history.validation_mae.push_back(validation_mae);
      if (validation_mae < history.best_validation_mae) {
        history.best_validation_mae = validation_mae;
        history.best_epoch = epoch;
        best_parameters = network.parameters();
      }
    } else {
      history.best_epoch = epoch;
      history.best_validation_mae = training_mae;
    }
    if (!std::isfinite(training_mae)) break;  // diverged: keep the best weights seen so far
    if (on_epoch && !on_epoch(epoch, training_mae, validation_mae)) break;
    if (early_stopping && epoch - history.best_epoch >= options.patience) {
      history.stopped_early = true;
      break;
    }
  }
  if (early_stopping && history.best_epoch > 0)
    network.mutable_parameters() = std::move(best_parameters);
  history.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return history;
}

Eigen::RowVectorXf MlpRegressor::predict(const Eigen::RowVectorXf& x) const {
  const Eigen::VectorXf xn = input_scaler.transform(x).transpose();
  Eigen::VectorXf yn(network.architecture().outputs);
  MlpWorkspace workspace;
  network.forward(xn, yn, workspace);
  return output_scaler.inverse_transform(yn.transpose());
}

Eigen::MatrixXf MlpRegressor::predict(const Eigen::MatrixXf& rows) const {
  const Eigen::MatrixXf xn = input_scaler.transform(rows).transpose();
  return output_scaler.inverse_transform(network.forward(xn).transpose());
}

ValidationSplit split_for_validation(Eigen::Index samples, float validation_fraction,
                                     std::uint64_t seed) {
  if (samples <= 0) throw std::invalid_argument("split_for_validation: no samples");
  if (!(validation_fraction >= 0.0F && validation_fraction < 1.0F))
    throw std::invalid_argument("split_for_validation: fraction must be in [0, 1)");
  std::vector<Eigen::Index> order(static_cast<std::size_t>(samples));
  for (Eigen::Index i = 0; i < samples; ++i) order[static_cast<std::size_t>(i)] = i;
  Rng rng(seed);
  rng.shuffle(order);
  auto n_val = static_cast<std::size_t>(
      std::lround(static_cast<double>(validation_fraction) * static_cast<double>(samples)));
  n_val = std::min(n_val, order.size() - 1U);
  ValidationSplit split;
  split.validation.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n_val));
  split.training.assign(order.begin() + static_cast<std::ptrdiff_t>(n_val), order.end());
  // Sorted, so the split is a set: the epoch shuffle alone decides the visiting order.
  std::sort(split.validation.begin(), split.validation.end());
  std::sort(split.training.begin(), split.training.end());
  return split;
}

MlpTrainingResult train_mlp(const Dataset& train, const ValidationSplit& split,
                            const Hyperparameters& hyperparameters, const TrainingOptions& options,
                            std::uint64_t init_seed, const EpochCallback& on_epoch) {
  if (train.size() == 0) throw std::invalid_argument("train_mlp: empty training set");
  MlpRegressor model;
  // Fitted on the training data only: whatever is used for testing never reaches this function.
  model.input_scaler = MinMaxScaler::fit(train.inputs);
  model.output_scaler = MinMaxScaler::fit(train.outputs);
  const MlpArchitecture arch{static_cast<int>(train.inputs.cols()),
                             static_cast<int>(train.outputs.cols()), hyperparameters.hidden_layers,
                             hyperparameters.neurons};
  TrainingOptions opts = options;
  opts.learning_rate = hyperparameters.learning_rate;
  Rng rng(init_seed);
  model.network = Mlp(arch, opts.initialisation, rng);
  const Eigen::MatrixXf xn = model.input_scaler.transform(train.inputs);
  const Eigen::MatrixXf yn = model.output_scaler.transform(train.outputs);
  const Eigen::MatrixXf tx = gather_columns(xn, split.training);
  const Eigen::MatrixXf ty = gather_columns(yn, split.training);
  const Eigen::MatrixXf vx = gather_columns(xn, split.validation);
  const Eigen::MatrixXf vy = gather_columns(yn, split.validation);
  MlpTrainingResult result;
  result.history = train_network(model.network, tx, ty, vx, vy, opts, rng, on_epoch);
  result.model = std::move(model);
  result.split = split;
  return result;
}

MlpTrainingResult train_mlp(const Dataset& train, const Hyperparameters& hyperparameters,
                            const TrainingOptions& options, std::uint64_t seed,
                            const EpochCallback& on_epoch) {
  const ValidationSplit split =
      split_for_validation(train.size(), options.validation_fraction, derive_seed(seed, 0xC0FFEEU));
  return train_mlp(train, split, hyperparameters, options, seed, on_epoch);
}

}  // namespace datethin::learning
