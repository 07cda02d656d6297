#pragma once
// Dataset complexity analysis (thesis 4.1, 5.3): PCA and LLE on min-max normalised tuples.
#include <Eigen/Core>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datethin/learning/normalization.hpp"

namespace datethin::learning {

struct PcaResult {
  std::vector<std::string> parameter_names;
  MinMaxScaler scaler;                       ///< the normalisation applied before the analysis
  Eigen::RowVectorXd mean;                   ///< of the normalised tuples
  Eigen::VectorXd explained_variance;        ///< eigenvalues of the sample covariance, descending
  Eigen::VectorXd explained_variance_ratio;  ///< share of the total variance per component
  Eigen::VectorXd cumulative_variance_ratio;
  /// components x parameters; row k is the unit direction of component k, the weight of each
  /// parameter in it (sign fixed so that the largest |weight| is positive).
  Eigen::MatrixXd loadings;
  Eigen::MatrixXd scores;  ///< samples x components

  /// Smallest number of components whose cumulative ratio reaches `fraction` (e.g. 0.95).
  [[nodiscard]] int components_for(double fraction) const;
  [[nodiscard]] nlohmann::json to_json() const;
};

/// PCA of `tuples` (samples x parameters) after min-max normalisation fitted on `tuples`.
[[nodiscard]] PcaResult principal_components(const Eigen::MatrixXf& tuples,
                                             std::vector<std::string> parameter_names);

struct LleOptions {
  int neighbours = 12;
  int dimensions = 3;
  /// Tikhonov term added to the local Gram matrix: C += regularisation * trace(C) * I (as
  /// scikit-learn), needed whenever k exceeds the data dimension.
  double regularisation = 1e-3;
};

struct LleResult {
  Eigen::MatrixXd embedding;    ///< samples x dimensions (unit-norm columns)
  Eigen::VectorXd eigenvalues;  ///< of M = (I - W)^T (I - W) for the kept coordinates
  std::vector<std::vector<Eigen::Index>> neighbours;  ///< per sample, nearest first
  /// mean over samples of |x_i - sum_j w_ij x_j|^2 in normalised units (how well the local
  /// linear patches reconstruct the data)
  double reconstruction_error = 0.0;
  /// sum over samples of |y_i - sum_j w_ij y_j|^2 (the embedding cost, = sum of `eigenvalues`)
  double embedding_cost = 0.0;

  [[nodiscard]] nlohmann::json to_json() const;
};

/// Locally linear embedding (Roweis and Saul 2000) of min-max normalised `tuples`.
/// Deterministic up to rounding: neighbour ties break by index, eigenvector signs are fixed.
[[nodiscard]] LleResult locally_linear_embedding(const Eigen::MatrixXf& tuples,
                                                 const LleOptions& options = {});

}  // namespace datethin::learning
