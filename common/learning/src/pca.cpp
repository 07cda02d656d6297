#include <Eigen/Eigenvalues>
#include <stdexcept>

#include "datethin/learning/complexity.hpp"

namespace datethin::learning {

namespace {
/// Flips each row so that its entry of largest magnitude is positive: a reproducible sign.
void fix_signs_rows(Eigen::MatrixXd& rows) {
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    Eigen::Index arg = 0;
    rows.row(r).cwiseAbs().maxCoeff(&arg);
    if (rows(r, arg) < 0.0) rows.row(r) *= -1.0;
  }
}
}  // namespace

int PcaResult::components_for(double fraction) const {
  for (Eigen::Index k = 0; k < cumulative_variance_ratio.size(); ++k)
    if (cumulative_variance_ratio(k) >= fraction - 1e-12) return static_cast<int>(k + 1);
  return static_cast<int>(cumulative_variance_ratio.size());
}

nlohmann::json PcaResult::to_json() const {
  nlohmann::json j;
  j["parameters"] = parameter_names;
  j["explained_variance"] = std::vector<double>(
      explained_variance.data(), explained_variance.data() + explained_variance.size());
  j["explained_variance_ratio"] =
      std::vector<double>(explained_variance_ratio.data(),
                          explained_variance_ratio.data() + explained_variance_ratio.size());
  j["cumulative_variance_ratio"] =
      std::vector<double>(cumulative_variance_ratio.data(),
                          cumulative_variance_ratio.data() + cumulative_variance_ratio.size());
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index k = 0; k < loadings.rows(); ++k) {
    nlohmann::json row;
    for (Eigen::Index p = 0; p < loadings.cols(); ++p)
      row[parameter_names[static_cast<std::size_t>(p)]] = loadings(k, p);
    rows.push_back(row);
  }
  j["loadings"] = rows;
  j["components_for_95_percent"] = components_for(0.95);
  return j;
}

PcaResult principal_components(const Eigen::MatrixXf& tuples,
                               std::vector<std::string> parameter_names) {
  if (tuples.rows() < 2) throw std::invalid_argument("PCA needs at least 2 samples");
  if (static_cast<Eigen::Index>(parameter_names.size()) != tuples.cols())
    throw std::invalid_argument("PCA: one name per parameter column is needed");
  PcaResult r;
  r.parameter_names = std::move(parameter_names);
  r.scaler = MinMaxScaler::fit(tuples);
  const Eigen::MatrixXd x = r.scaler.transform(tuples).cast<double>();
  r.mean = x.colwise().mean();
  const Eigen::MatrixXd centred = x.rowwise() - r.mean;
  const Eigen::MatrixXd covariance =
      (centred.transpose() * centred) / static_cast<double>(x.rows() - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(covariance);
  const Eigen::Index p = covariance.rows();
  r.explained_variance.resize(p);
  r.loadings.resize(p, p);
  for (Eigen::Index k = 0; k < p; ++k) {  // the solver sorts ascending; we want descending
    r.explained_variance(k) = std::max(0.0, eig.eigenvalues()(p - 1 - k));
    r.loadings.row(k) = eig.eigenvectors().col(p - 1 - k).transpose();
  }
  fix_signs_rows(r.loadings);
  const double total = r.explained_variance.sum();
  r.explained_variance_ratio =
      total > 0.0 ? Eigen::VectorXd(r.explained_variance / total) : Eigen::VectorXd::Zero(p);
  r.cumulative_variance_ratio.resize(p);
  double running = 0.0;
  for (Eigen::Index k = 0; k < p; ++k)
    r.cumulative_variance_ratio(k) = (running += r.explained_variance_ratio(k));
  r.scores = centred * r.loadings.transpose();
  return r;
}

}  // namespace datethin::learning
