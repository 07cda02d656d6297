#include "datethin/learning/normalization.hpp"

#include <stdexcept>

namespace datethin::learning {

MinMaxScaler MinMaxScaler::fit(const Eigen::MatrixXf& rows) {
  if (rows.rows() == 0) throw std::invalid_argument("MinMaxScaler::fit: no samples");
  return MinMaxScaler{rows.colwise().minCoeff(), rows.colwise().maxCoeff()};
}

Eigen::RowVectorXf MinMaxScaler::scale() const {
  Eigen::RowVectorXf s(min.size());
  for (Eigen::Index i = 0; i < min.size(); ++i) {
    const float r = max(i) - min(i);
    s(i) = r > 0.0F ? 1.0F / r : 0.0F;
  }
  return s;
}

Eigen::MatrixXf MinMaxScaler::transform(const Eigen::MatrixXf& rows) const {
  if (rows.cols() != min.size())
    throw std::invalid_argument("MinMaxScaler::transform: column count mismatch");
  return (rows.rowwise() - min).array().rowwise() * scale().array();
}

Eigen::MatrixXf MinMaxScaler::inverse_transform(const Eigen::MatrixXf& rows) const {
  if (rows.cols() != min.size())
    throw std::invalid_argument("MinMaxScaler::inverse_transform: column count mismatch");
  return (rows.array().rowwise() * range().array()).matrix().rowwise() + min;
}

}  // namespace datethin::learning
