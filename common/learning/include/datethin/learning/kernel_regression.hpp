#pragma once
// Kernel regression, the second mapping method: Nadaraya-Watson with a Gaussian kernel (bandwidth
// by leave-one-out cross-validation) and Gaussian kernel ridge regression (bandwidth and ridge by
// exact leave-one-out, from one eigendecomposition per bandwidth). Both work on min-max normalised
// inputs and outputs fitted on the training set; the bandwidth is in normalised input units.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "datethin/learning/dataset.hpp"
#include "datethin/learning/normalization.hpp"

namespace datethin::learning {

enum class KernelMethod { nadaraya_watson, kernel_ridge };
[[nodiscard]] const char* to_string(KernelMethod method) noexcept;
/// "nadaraya_watson" or "kernel_ridge"; throws std::invalid_argument otherwise.
[[nodiscard]] KernelMethod kernel_method_from_string(const std::string& name);

struct KernelOptions {
  /// Candidate bandwidths; empty = a log-spaced default grid for the method (NW: half the median
  /// nearest-neighbour distance ... 1, 40 values; ridge: 0.03 ... 10, 18 values).
  std::vector<float> bandwidths;
  /// Candidate ridge values (kernel ridge only); empty = 1e-8 ... 1 by decades.
  std::vector<float> ridges;
};

/// Gaussian kernel k(x, x') = exp(-|x - x'|^2 / (2 h^2)) on normalised inputs.
struct KernelRegressor {
  KernelMethod method = KernelMethod::nadaraya_watson;
  MinMaxScaler input_scaler;
  MinMaxScaler output_scaler;
  Eigen::MatrixXf centres;  ///< normalised training inputs, one per column (inputs x n)
  Eigen::MatrixXf
      coefficients;  ///< n x outputs: normalised targets (NW) or dual weights alpha (ridge)
  Eigen::RowVectorXf
      offset;  ///< added to the ridge prediction (normalised training mean); zero for NW
  float bandwidth = 0.0F;
  float ridge = 0.0F;  ///< 0 for NW

  [[nodiscard]] Eigen::RowVectorXf predict(const Eigen::RowVectorXf& x) const;
  [[nodiscard]] Eigen::MatrixXf predict(const Eigen::MatrixXf& rows) const;
  /// Checks sizes and finiteness; throws std::invalid_argument naming the problem.
  void validate() const;
};

struct KernelFitReport {
  std::vector<float> bandwidths;
  std::vector<float> ridges;  ///< {0} for NW
  Eigen::MatrixXd
      cross_validation_mae;  ///< ridges x bandwidths, LOO MAE in normalised output units
  float bandwidth = 0.0F;
  float ridge = 0.0F;
  double best_mae = 0.0;
};

[[nodiscard]] KernelRegressor fit_nadaraya_watson(const Dataset& train,
                                                  const KernelOptions& options = {},
                                                  KernelFitReport* report = nullptr);
[[nodiscard]] KernelRegressor fit_kernel_ridge(const Dataset& train,
                                               const KernelOptions& options = {},
                                               KernelFitReport* report = nullptr);

}  // namespace datethin::learning
