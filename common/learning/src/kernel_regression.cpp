#include "datethin/learning/kernel_regression.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace datethin::learning {
namespace {

std::vector<float> log_grid(double lo, double hi, int count) {
  std::vector<float> out;
  for (int i = 0; i < count; ++i)
    out.push_back(static_cast<float>(lo * std::pow(hi / lo, static_cast<double>(i) / (count - 1))));
  return out;
}

/// Pairwise squared distances between the columns of `a` (double, for the CV arithmetic).
Eigen::MatrixXd squared_distances(const Eigen::MatrixXd& a) {
  const Eigen::VectorXd norms = a.colwise().squaredNorm().transpose();
  Eigen::MatrixXd d = (-2.0 * a.transpose() * a).colwise() + norms;
  d.rowwise() += norms.transpose();
  return d.cwiseMax(0.0);
}

struct Prepared {
  MinMaxScaler in, out;
  Eigen::MatrixXf centres;  // inputs x n
  Eigen::MatrixXd y;        // n x outputs, normalised
  Eigen::MatrixXd d2;       // n x n
};

Prepared prepare(const Dataset& train) {
  if (train.size() < 3)
    throw std::invalid_argument("kernel regression needs at least 3 training samples");
  Prepared p;
  p.in = MinMaxScaler::fit(train.inputs);
  p.out = MinMaxScaler::fit(train.outputs);
  p.centres = p.in.transform(train.inputs).transpose();
  p.y = p.out.transform(train.outputs).cast<double>();
  p.d2 = squared_distances(p.centres.cast<double>());
  return p;
}

void check_positive(const std::vector<float>& values, const char* what) {
  if (values.empty())
    throw std::invalid_argument(std::string("kernel regression: no candidate ") + what);
  for (const float v : values)
    if (!(v > 0.0F) || !std::isfinite(v))
      throw std::invalid_argument(std::string("kernel regression: ") + what + " must be positive");
}

}  // namespace

const char* to_string(KernelMethod method) noexcept {
  return method == KernelMethod::nadaraya_watson ? "nadaraya_watson" : "kernel_ridge";
}

KernelMethod kernel_method_from_string(const std::string& name) {
  if (name == "nadaraya_watson") return KernelMethod::nadaraya_watson;
  if (name == "kernel_ridge") return KernelMethod::kernel_ridge;
  throw std::invalid_argument("unknown kernel method '" + name +
                              "' (known: nadaraya_watson, kernel_ridge)");
}

void KernelRegressor::validate() const {
  const Eigen::Index n = centres.cols();
  if (n == 0) throw std::invalid_argument("kernel model has no centres");
  if (centres.rows() != input_scaler.features())
    throw std::invalid_argument("kernel centres do not match the input count");
  if (coefficients.rows() != n || coefficients.cols() != output_scaler.features())
    throw std::invalid_argument("kernel coefficients are not centres x outputs");
  if (offset.size() != output_scaler.features())
    throw std::invalid_argument("kernel offset does not match the output count");
  if (!(bandwidth > 0.0F) || !std::isfinite(bandwidth))
    throw std::invalid_argument("kernel bandwidth must be positive");
  if (!(ridge >= 0.0F) || !std::isfinite(ridge))
    throw std::invalid_argument("kernel ridge must be >= 0");
  if (!centres.allFinite() || !coefficients.allFinite() || !offset.allFinite())
    throw std::invalid_argument("kernel model holds a NaN or infinite value");
}

Eigen::MatrixXf KernelRegressor::predict(const Eigen::MatrixXf& rows) const {
  if (rows.cols() != centres.rows())
    throw std::invalid_argument("kernel predict: input count mismatch");
  const Eigen::MatrixXf xn = input_scaler.transform(rows);
  const Eigen::Index n = centres.cols();
  const Eigen::Index dims = centres.rows();
  const Eigen::Index outputs = coefficients.cols();
  const double inv2h2 =
      1.0 / (2.0 * static_cast<double>(bandwidth) * static_cast<double>(bandwidth));
  // Plain loops in double: a fixed summation order, so a loaded model predicts bit for bit what the
  // trained one did, whatever the buffer alignment (Eigen's vector kernels peel by alignment).
  std::vector<double> d2(static_cast<std::size_t>(n));
  std::vector<double> acc(static_cast<std::size_t>(outputs));
  Eigen::MatrixXf out(rows.rows(), outputs);
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < n; ++j) {
      double s = 0.0;
      for (Eigen::Index c = 0; c < dims; ++c) {
        const double diff = static_cast<double>(xn(r, c)) - static_cast<double>(centres(c, j));
        s += diff * diff;
      }
      d2[static_cast<std::size_t>(j)] = s;
      nearest = std::min(nearest, s);
    }
    // NW shifts by the nearest centre so far-away queries do not underflow to 0 / 0.
    const double shift = method == KernelMethod::nadaraya_watson ? nearest : 0.0;
    std::fill(acc.begin(), acc.end(), 0.0);
    double weight_sum = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double k = std::exp(-(d2[static_cast<std::size_t>(j)] - shift) * inv2h2);
      weight_sum += k;
      for (Eigen::Index o = 0; o < outputs; ++o)
        acc[static_cast<std::size_t>(o)] += k * static_cast<double>(coefficients(j, o));
    }
    for (Eigen::Index o = 0; o < outputs; ++o) {
      const double a = acc[static_cast<std::size_t>(o)];
      const double yn = method == KernelMethod::nadaraya_watson
                            ? a / weight_sum
                            : a + static_cast<double>(offset(o));
      out(r, o) = static_cast<float>(yn);
    }
  }
  return output_scaler.inverse_transform(out);
}

Eigen::RowVectorXf KernelRegressor::predict(const Eigen::RowVectorXf& x) const {
  return predict(Eigen::MatrixXf(x));
}

KernelRegressor fit_nadaraya_watson(const Dataset& train, const KernelOptions& options,
                                    KernelFitReport* report) {
  const Prepared p = prepare(train);
  const Eigen::Index n = p.d2.rows();
  // Per-row shift by the nearest other sample keeps exp() away from underflow for small h.
  Eigen::VectorXd nearest(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double m = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < n; ++j)
      if (j != i) m = std::min(m, p.d2(i, j));
    nearest(i) = m;
  }
  // Default candidates scale with the data: from half the median nearest-neighbour distance (below
  // that a Gaussian average is a nearest-neighbour rule) to the whole normalised range.
  std::vector<double> spacing(nearest.data(), nearest.data() + n);
  std::nth_element(spacing.begin(), spacing.begin() + n / 2, spacing.end());
  const double lo = std::max(1e-4, 0.5 * std::sqrt(spacing[static_cast<std::size_t>(n / 2)]));
  const std::vector<float> bandwidths =
      options.bandwidths.empty() ? log_grid(std::min(lo, 0.5), 1.0, 40) : options.bandwidths;
  check_positive(bandwidths, "bandwidths");
  Eigen::MatrixXd cv(1, static_cast<Eigen::Index>(bandwidths.size()));
  std::size_t best = 0;
  for (std::size_t b = 0; b < bandwidths.size(); ++b) {
    const double h = bandwidths[b];
    const double inv2h2 = 1.0 / (2.0 * h * h);
    Eigen::MatrixXd k = (-(p.d2.colwise() - nearest).array() * inv2h2).exp().matrix();
    k.diagonal().setZero();  // leave one out
    const Eigen::MatrixXd pred = (k * p.y).array().colwise() / k.rowwise().sum().array();
    cv(0, static_cast<Eigen::Index>(b)) = (pred - p.y).cwiseAbs().mean();
    if (cv(0, static_cast<Eigen::Index>(b)) < cv(0, static_cast<Eigen::Index>(best))) best = b;
  }
  KernelRegressor model;
  model.method = KernelMethod::nadaraya_watson;
  model.input_scaler = p.in;
  model.output_scaler = p.out;
  model.centres = p.centres;
  model.coefficients = p.y.cast<float>();
  model.offset = Eigen::RowVectorXf::Zero(p.y.cols());
  model.bandwidth = bandwidths[best];
  model.ridge = 0.0F;
  if (report)
    *report = {bandwidths,      {0.0F}, cv,
               model.bandwidth, 0.0F,   cv(0, static_cast<Eigen::Index>(best))};
  return model;
}

KernelRegressor fit_kernel_ridge(const Dataset& train, const KernelOptions& options,
                                 KernelFitReport* report) {
  const Prepared p = prepare(train);
  const std::vector<float> bandwidths =
      options.bandwidths.empty() ? log_grid(0.03, 10.0, 18) : options.bandwidths;
  const std::vector<float> ridges =
      options.ridges.empty() ? log_grid(1e-8, 1.0, 9) : options.ridges;
  check_positive(bandwidths, "bandwidths");
  check_positive(ridges, "ridges");
  const Eigen::RowVectorXd mean = p.y.colwise().mean();
  const Eigen::MatrixXd yc = p.y.rowwise() - mean;
  Eigen::MatrixXd cv(static_cast<Eigen::Index>(ridges.size()),
                     static_cast<Eigen::Index>(bandwidths.size()));
  double best_mae = std::numeric_limits<double>::infinity();
  std::size_t best_b = 0, best_r = 0;
  for (std::size_t b = 0; b < bandwidths.size(); ++b) {
    const double h = bandwidths[b];
    const Eigen::MatrixXd k = (-p.d2.array() / (2.0 * h * h)).exp().matrix();
    // K = Q diag(l) Q^T: for every ridge, the hat matrix is Q diag(l / (l + ridge)) Q^T and the
    // exact leave-one-out residual is (y_i - y_hat_i) / (1 - H_ii).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(k);
    const Eigen::VectorXd l = eig.eigenvalues().cwiseMax(0.0);
    const Eigen::MatrixXd& q = eig.eigenvectors();
    const Eigen::MatrixXd qty = q.transpose() * yc;
    const Eigen::MatrixXd q2 = q.cwiseAbs2();
    for (std::size_t r = 0; r < ridges.size(); ++r) {
      // The dual weights are stored as float32: a system conditioned worse than 1e6 would lose the
      // prediction to cancellation (seen: large bandwidth, ridge 1e-8), so such pairs are not
      // candidates.
      if (l.maxCoeff() / static_cast<double>(ridges[r]) > 1e6) {
        cv(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(b)) =
            std::numeric_limits<double>::infinity();
        continue;
      }
      const Eigen::VectorXd shrink = l.array() / (l.array() + static_cast<double>(ridges[r]));
      const Eigen::MatrixXd fitted = q * (qty.array().colwise() * shrink.array()).matrix();
      const Eigen::VectorXd hat_diag = q2 * shrink;
      const Eigen::MatrixXd loo =
          (yc - fitted).array().colwise() / (1.0 - hat_diag.array()).max(1e-12);
      const double mae = loo.cwiseAbs().mean();
      cv(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(b)) = mae;
      if (mae < best_mae) {
        best_mae = mae;
        best_b = b;
        best_r = r;
      }
    }
  }
  const double h = bandwidths[best_b];
  const Eigen::MatrixXd k = (-p.d2.array() / (2.0 * h * h)).exp().matrix();
  Eigen::MatrixXd system = k;
  system.diagonal().array() += static_cast<double>(ridges[best_r]);
  const Eigen::MatrixXd alpha = system.llt().solve(yc);
  KernelRegressor model;
  model.method = KernelMethod::kernel_ridge;
  model.input_scaler = p.in;
  model.output_scaler = p.out;
  model.centres = p.centres;
  model.coefficients = alpha.cast<float>();
  model.offset = mean.cast<float>();
  model.bandwidth = bandwidths[best_b];
  model.ridge = ridges[best_r];
  if (!model.coefficients.allFinite())
    throw std::runtime_error("kernel ridge: the solve produced non-finite weights");
  if (report) *report = {bandwidths, ridges, cv, model.bandwidth, model.ridge, best_mae};
  return model;
}

}  // namespace datethin::learning
