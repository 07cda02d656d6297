#pragma once
// Min-max normalisation to [0, 1], fitted on training data only and stored with every model.
#include <Eigen/Core>

namespace datethin::learning {

struct MinMaxScaler {
  Eigen::RowVectorXf min;  ///< per column, from the training set
  Eigen::RowVectorXf max;

  /// Fits per-column minimum and maximum of `rows` (samples x features).
  [[nodiscard]] static MinMaxScaler fit(const Eigen::MatrixXf& rows);

  /// (x - min) / (max - min); a constant column (max == min) maps to 0 instead of dividing by zero.
  [[nodiscard]] Eigen::MatrixXf transform(const Eigen::MatrixXf& rows) const;
  [[nodiscard]] Eigen::MatrixXf inverse_transform(const Eigen::MatrixXf& rows) const;
  /// Per-column factor 1 / (max - min), or 0 for a constant column.
  [[nodiscard]] Eigen::RowVectorXf scale() const;
  /// Per-column max - min.
  [[nodiscard]] Eigen::RowVectorXf range() const { return max - min; }
  [[nodiscard]] Eigen::Index features() const noexcept { return min.size(); }
};

}  // namespace datethin::learning
