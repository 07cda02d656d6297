#pragma once
// Single-sample MLP inference with IEEE float16 weights (reduced-precision copy of an Mlp).
//
// Why: a 21 x 128 network's float32 weights are 1.3 MB, more than the per-core L2 cache, so every
// single-sample pass streams them from L3. As float16 they are 0.66 MB, half the traffic; the
// products still run in float32 (each weight is widened with F16C on load), biases stay float32.
// float16 keeps 11 significant bits: a weight's relative rounding error is at most 2^-11 (test_mlp
// checks the predictions against float32 on a trained network). A ReLU zeroes about half the units
// of a layer; the next layer reads the weight columns of the others only (exact: 0 * w adds
// nothing). The float32 Mlp stays the model of record (training, model files); this is a derived,
// read-only copy.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "datethin/learning/aligned.hpp"
#include "datethin/learning/mlp.hpp"

namespace datethin::learning {

class HalfPrecisionMlp {
 public:
  HalfPrecisionMlp() = default;
  /// Rounds `network`'s weights to float16 (nearest even); throws std::invalid_argument when a
  /// weight is outside float16's range (|w| > 65504).
  explicit HalfPrecisionMlp(const Mlp& network);

  [[nodiscard]] const MlpArchitecture& architecture() const noexcept { return architecture_; }

  /// One sample on normalised data; no allocation once `workspace` has grown to the layer width.
  void forward(Eigen::Ref<const Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> y,
               MlpWorkspace& workspace) const;

  /// Bytes of weights read per sample (float16 weights plus float32 biases).
  [[nodiscard]] std::size_t weight_bytes() const noexcept;

 private:
  struct Layer {
    int inputs = 0;
    int outputs = 0;
    int padded_outputs = 0;   ///< outputs rounded up to a multiple of 8 (zero rows)
    std::size_t weights = 0;  ///< offset into half_weights_: padded_outputs x inputs, column-major
    std::size_t bias = 0;     ///< offset into biases_: padded_outputs floats
  };
  MlpArchitecture architecture_{};
  std::vector<Layer> layers_;
  std::vector<std::uint16_t, CacheAlignedAllocator<std::uint16_t>> half_weights_;
  AlignedFloats biases_;
};

}  // namespace datethin::learning
