#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "datethin/learning/complexity.hpp"

namespace datethin::learning {

nlohmann::json LleResult::to_json() const {
  nlohmann::json j;
  j["dimensions"] = embedding.cols();
  j["samples"] = embedding.rows();
  j["eigenvalues"] =
      std::vector<double>(eigenvalues.data(), eigenvalues.data() + eigenvalues.size());
  j["reconstruction_error"] = reconstruction_error;
  j["embedding_cost"] = embedding_cost;
  return j;
}

LleResult locally_linear_embedding(const Eigen::MatrixXf& tuples, const LleOptions& options) {
  const Eigen::Index n = tuples.rows();
  const Eigen::Index k = options.neighbours;
  const Eigen::Index d = options.dimensions;
  if (k < 1 || d < 1)
    throw std::invalid_argument("LLE: neighbours and dimensions must be positive");
  if (n < k + 1 || n < d + 2)
    throw std::invalid_argument("LLE: too few samples for the neighbours and dimensions asked");
  if (!(options.regularisation > 0.0))
    throw std::invalid_argument("LLE: regularisation must be positive");

  const Eigen::MatrixXd x = MinMaxScaler::fit(tuples).transform(tuples).cast<double>();
  const Eigen::VectorXd norms = x.rowwise().squaredNorm();
  Eigen::MatrixXd d2 = (-2.0 * x * x.transpose()).colwise() + norms;
  d2.rowwise() += norms.transpose();

  LleResult result;
  result.neighbours.resize(static_cast<std::size_t>(n));
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n, n);  // reconstruction weights, row i for sample i
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  double reconstruction = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::swap(order[static_cast<std::size_t>(i)], order.back());  // exclude the sample itself
    const auto less = [&](Eigen::Index a, Eigen::Index b) {
      return d2(i, a) < d2(i, b) || (d2(i, a) == d2(i, b) && a < b);
    };
    std::partial_sort(order.begin(), order.begin() + k, order.end() - 1, less);
    auto& nb = result.neighbours[static_cast<std::size_t>(i)];
    nb.assign(order.begin(), order.begin() + k);

    Eigen::MatrixXd z(k, x.cols());
    for (Eigen::Index j = 0; j < k; ++j)
      z.row(j) = x.row(nb[static_cast<std::size_t>(j)]) - x.row(i);
    Eigen::MatrixXd gram = z * z.transpose();
    const double trace = gram.trace();
    gram.diagonal().array() += options.regularisation * (trace > 0.0 ? trace : 1.0);
    Eigen::VectorXd wi = gram.ldlt().solve(Eigen::VectorXd::Ones(k));
    wi /= wi.sum();
    Eigen::RowVectorXd reconstructed = Eigen::RowVectorXd::Zero(x.cols());
    for (Eigen::Index j = 0; j < k; ++j) {
      w(i, nb[static_cast<std::size_t>(j)]) = wi(j);
      reconstructed += wi(j) * x.row(nb[static_cast<std::size_t>(j)]);
    }
    reconstruction += (x.row(i) - reconstructed).squaredNorm();
  }
  result.reconstruction_error = reconstruction / static_cast<double>(n);

  // The embedding is given by the bottom eigenvectors of M = (I - W)^T (I - W), skipping the
  // constant one (eigenvalue ~ 0).
  Eigen::MatrixXd i_minus_w = -w;
  i_minus_w.diagonal().array() += 1.0;
  const Eigen::MatrixXd m = i_minus_w.transpose() * i_minus_w;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
  if (eig.info() != Eigen::Success) throw std::runtime_error("LLE: eigendecomposition failed");
  result.embedding = eig.eigenvectors().middleCols(1, d);
  result.eigenvalues = eig.eigenvalues().segment(1, d);
  for (Eigen::Index c = 0; c < d; ++c) {
    Eigen::Index arg = 0;
    result.embedding.col(c).cwiseAbs().maxCoeff(&arg);
    if (result.embedding(arg, c) < 0.0) result.embedding.col(c) *= -1.0;
  }
  result.embedding_cost = result.eigenvalues.sum();
  return result;
}

}  // namespace datethin::learning
