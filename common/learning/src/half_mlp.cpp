#include "datethin/learning/half_mlp.hpp"

#include "dense_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace datethin::learning {

using kernels::to_half;

HalfPrecisionMlp::HalfPrecisionMlp(const Mlp& network) : architecture_(network.architecture()) {
  const auto sizes = architecture_.layer_sizes();
  std::size_t weights = 0, biases = 0;
  for (std::size_t l = 1; l < sizes.size(); ++l) {
    Layer layer;
    layer.inputs = sizes[l - 1];
    layer.outputs = sizes[l];
    layer.padded_outputs = (sizes[l] + 7) / 8 * 8;
    layer.weights = weights;
    layer.bias = biases;
    // Column starts stay 16-byte aligned: padded_outputs is a multiple of 8 halves.
    weights +=
        static_cast<std::size_t>(layer.padded_outputs) * static_cast<std::size_t>(layer.inputs);
    biases += static_cast<std::size_t>(layer.padded_outputs);
    layers_.push_back(layer);
  }
  half_weights_.assign(weights, 0);
  biases_.assign(biases, 0.0F);
  const auto& p = network.parameters();
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const Layer& layer = layers_[l];
    const float* w = p.data() + network.weight_offset(l);
    for (int i = 0; i < layer.inputs; ++i) {
      for (int o = 0; o < layer.outputs; ++o) {
        const float v = w[static_cast<std::size_t>(o) +
                          static_cast<std::size_t>(i) * static_cast<std::size_t>(layer.outputs)];
        if (!(std::abs(v) <= 65504.0F))
          throw std::invalid_argument("HalfPrecisionMlp: weight " + std::to_string(v) +
                                      " of layer " + std::to_string(l) +
                                      " is outside the float16 range");
        half_weights_[layer.weights + static_cast<std::size_t>(o) +
                      static_cast<std::size_t>(i) *
                          static_cast<std::size_t>(layer.padded_outputs)] = to_half(v);
      }
    }
    const float* b =
        w + static_cast<std::size_t>(layer.outputs) * static_cast<std::size_t>(layer.inputs);
    std::copy(b, b + layer.outputs, biases_.begin() + static_cast<std::ptrdiff_t>(layer.bias));
  }
}

std::size_t HalfPrecisionMlp::weight_bytes() const noexcept {
  return half_weights_.size() * sizeof(std::uint16_t) + biases_.size() * sizeof(float);
}

void HalfPrecisionMlp::forward(Eigen::Ref<const Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> y,
                               MlpWorkspace& workspace) const {
  if (layers_.empty()) throw std::logic_error("HalfPrecisionMlp::forward: no network");
  if (x.size() != architecture_.inputs || y.size() != architecture_.outputs)
    throw std::invalid_argument("HalfPrecisionMlp::forward: input or output size mismatch");
  std::size_t width = static_cast<std::size_t>(architecture_.inputs);
  for (const auto& layer : layers_)
    width = std::max(width, static_cast<std::size_t>(layer.padded_outputs));
  if (workspace.ping.size() < width) workspace.ping.resize(width);
  if (workspace.pong.size() < width) workspace.pong.resize(width);
  float* in = workspace.ping.data();
  float* out = workspace.pong.data();
  if (workspace.active.size() < width) workspace.active.resize(width);
  int* active = workspace.active.data();
  int count = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    in[i] = x(i);
    if (in[i] != 0.0F) active[count++] = static_cast<int>(i);
  }
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const Layer& layer = layers_[l];
    const bool relu = l + 1 < layers_.size();
    const std::uint16_t* w = half_weights_.data() + layer.weights;
    const float* b = biases_.data() + layer.bias;
    const auto ld = static_cast<std::size_t>(layer.padded_outputs);
    kernels::half_layer(w, ld, layer.padded_outputs, b, in, active, count, out, relu);
    if (relu) {
      // The next layer reads only the units this ReLU left above zero (about half of them).
      count = 0;
      for (int unit = 0; unit < layer.outputs; ++unit) {
        active[count] = unit;
        count += out[unit] != 0.0F ? 1 : 0;
      }
    }
    std::swap(in, out);
  }
  for (Eigen::Index o = 0; o < y.size(); ++o) y(o) = in[o];
}

}  // namespace datethin::learning
