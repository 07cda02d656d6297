#include "datethin/motion/dmp.hpp"

#include <Eigen/Cholesky>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "datethin/motion/similarity.hpp"

namespace datethin::motion {

namespace {
// Terms below 1e-12 of the largest are dropped: at most ~1e-10 relative change of the shape term
// (far below the 1e-5 m reproduction target), and it cuts the early, heavy-tailed phase Gaussians.
constexpr double kSkipExponent = 27.6;  // exp(-27.6) ~ 1e-12

// Symplectic Euler update of the three transformation systems; shared by step() and by fit()'s
// inverse.
inline double spring_force(const DmpConfig& c, double goal, double y, double z) {
  return c.alpha_z * (c.beta_z * (goal - y) - z);
}
}  // namespace

BasisSet::BasisSet(int basis_count, double alpha_x, double overlap) : alpha_x_(alpha_x) {
  if (!(overlap > 0.0 && overlap < 1.0))
    throw std::invalid_argument("BasisSet: overlap must be in (0, 1)");
  if (basis_count < 2)
    throw std::invalid_argument("BasisSet: basis_count must be >= 2, got " +
                                std::to_string(basis_count));
  centers_.resize(static_cast<std::size_t>(basis_count));
  widths_.resize(static_cast<std::size_t>(basis_count));
  for (int i = 0; i < basis_count; ++i) {
    const double t_rel = static_cast<double>(i) / static_cast<double>(basis_count - 1);
    centers_[static_cast<std::size_t>(i)] = std::exp(-alpha_x * t_rel);
  }
  for (std::size_t i = 0; i < centers_.size(); ++i) {
    const double gap =
        (i + 1 < centers_.size()) ? centers_[i] - centers_[i + 1] : centers_[i - 1] - centers_[i];
    // Neighbours cross at height `overlap`: exp(-h (gap/2)^2) = overlap.
    widths_[i] = -4.0 * std::log(overlap) / (gap * gap);
  }
}

BasisSet::Band BasisSet::activations(double canonical_phase, double* out) const noexcept {
  const int n = size();
  const auto e = [&](int i) {
    const double d = canonical_phase - centers_[static_cast<std::size_t>(i)];
    return widths_[static_cast<std::size_t>(i)] * d * d;
  };
  // Centres are equally spaced in time: the phase's own time gives the nearest centre directly,
  // then a local descent (the exponent is unimodal in i) fixes rounding.
  int m = n - 1;
  if (canonical_phase > 0.0) {
    const double t_rel = -std::log(canonical_phase) / alpha_x_;
    m = static_cast<int>(std::lround(std::clamp(t_rel, 0.0, 1.0) * (n - 1)));
  }
  double e_min = e(m);
  while (m > 0 && e(m - 1) < e_min) e_min = e(--m);
  while (m + 1 < n && e(m + 1) < e_min) e_min = e(++m);
  // Expand the band, keeping each exponent in out[] so it is computed once.
  out[m] = e_min;
  int first = m;
  int last = m + 1;
  while (first > 0) {
    const double ei = e(first - 1);
    if (ei - e_min > kSkipExponent) break;
    out[--first] = ei;
  }
  while (last < n) {
    const double ei = e(last);
    if (ei - e_min > kSkipExponent) break;
    out[last++] = ei;
  }
  double sum = 0.0;
  for (int i = first; i < last; ++i) {
    const double v = std::exp(e_min - out[i]);
    out[i] = v;
    sum += v;
  }
  const double k = canonical_phase / sum;  // sum >= 1 (the largest term is exp(0))
  for (int i = first; i < last; ++i) out[i] *= k;
  return {first, last};
}

void BasisSet::activations_dense(double canonical_phase, double* out) const noexcept {
  const Band b = activations(canonical_phase, out);
  for (int i = 0; i < b.first; ++i) out[i] = 0.0;
  for (int i = b.last; i < size(); ++i) out[i] = 0.0;
}

Dmp::Dmp(const DmpConfig& config, Weights weights, const Eigen::Vector3d& demo_start_m,
         const Eigen::Vector3d& demo_goal_m, double demo_tau_s)
    : config_(config),
      basis_(config.basis_count, config.alpha_x, config.basis_overlap),
      weights_(std::move(weights)),
      demo_start_m_(demo_start_m),
      demo_goal_m_(demo_goal_m),
      demo_tau_s_(demo_tau_s) {
  if (weights_.rows() != config.basis_count)
    throw std::invalid_argument("Dmp: weights have " + std::to_string(weights_.rows()) +
                                " rows, basis_count is " + std::to_string(config.basis_count));
  if (config.basis_count > DmpRunner::kMaxBasis)
    throw std::invalid_argument("Dmp: basis_count above " + std::to_string(DmpRunner::kMaxBasis));
  if (!(demo_tau_s > 0.0)) throw std::invalid_argument("Dmp: demo tau must be > 0");
}

Dmp Dmp::fit(const DmpConfig& config, const std::vector<Eigen::Vector3d>& positions_m,
             double dt_s) {
  const std::size_t n = positions_m.size();
  if (n < 3)
    throw std::invalid_argument("Dmp::fit: need at least 3 samples, got " + std::to_string(n));
  if (!(dt_s > 0.0)) throw std::invalid_argument("Dmp::fit: dt must be > 0");
  if (config.basis_count > DmpRunner::kMaxBasis || config.basis_count < 2)
    throw std::invalid_argument("Dmp::fit: basis_count out of range");
  for (const Eigen::Vector3d& p : positions_m)
    if (!p.allFinite())
      throw std::invalid_argument("Dmp::fit: demo contains a non-finite position");
  const double tau = dt_s * static_cast<double>(n - 1);
  const Eigen::Vector3d y0 = positions_m.front();
  const Eigen::Vector3d g = positions_m.back();
  const double k_spring = config.alpha_z * config.beta_z;
  const BasisSet basis(config.basis_count, config.alpha_x, config.basis_overlap);
  const int nb = config.basis_count;
  const Eigen::Index rows = static_cast<Eigen::Index>(n - 1);

  // Invert the integrator: z_{k+1} = tau (y_{k+1} - y_k) / dt, z_0 = 0 (demo at rest), then
  // F_k = tau (z_{k+1} - z_k) / dt - spring(y_k, z_k); shape target s_k = F_k / K + (g - y0) x_k.
  // Normal equations accumulated over each sample's active band only (the Gram matrix is banded).
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(nb, nb);
  Eigen::Matrix<double, Eigen::Dynamic, 3> rhs =
      Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(nb, 3);
  double act[DmpRunner::kMaxBasis];
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  for (Eigen::Index k = 0; k < rows; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const double x = std::exp(-config.alpha_x * static_cast<double>(k) * dt_s / tau);
    const BasisSet::Band band = basis.activations(x, act);
    const Eigen::Vector3d z_next = tau * (positions_m[ku + 1] - positions_m[ku]) / dt_s;
    Eigen::Vector3d target;
    for (int a = 0; a < 3; ++a) {
      const double force =
          tau * (z_next[a] - z[a]) / dt_s - spring_force(config, g[a], positions_m[ku][a], z[a]);
      target[a] = force / k_spring + (g[a] - y0[a]) * x;
    }
    for (int i = band.first; i < band.last; ++i) {
      for (int j = band.first; j <= i; ++j) gram(i, j) += act[i] * act[j];
      rhs.row(i) += act[i] * target.transpose();
    }
    z = z_next;
  }
  // A tiny ridge keeps the system solvable when a basis function sees almost no samples.
  const double ridge = 1e-12 * gram.trace() / nb;
  gram.diagonal().array() += ridge;
  Weights w = gram.selfadjointView<Eigen::Lower>().ldlt().solve(rhs);
  return Dmp(config, std::move(w), y0, g, tau);
}

DmpRunner::DmpRunner(const Dmp& dmp, const Eigen::Vector3d& start_m, const Eigen::Vector3d& goal_m,
                     double tau_s, const Eigen::Vector3d& initial_velocity_mps)
    : dmp_(&dmp),
      start_m_(start_m),
      goal_m_(goal_m),
      tau_s_(tau_s),
      z_(tau_s * initial_velocity_mps) {
  if (!(tau_s > 0.0)) throw std::invalid_argument("DmpRunner: tau must be > 0");
  if (dmp.weights().rows() < 2)
    throw std::invalid_argument("DmpRunner: the Dmp has no fitted weights");
  state_.position_m = start_m;
  state_.velocity_mps = initial_velocity_mps;
  update_shape_transform();
}

void DmpRunner::update_shape_transform() noexcept {
  if (dmp_->config().shape_scaling == ShapeScaling::similarity) {
    shape_transform_ =
        similarity_for(dmp_->demo_start(), dmp_->demo_goal(), start_m_, goal_m_).linear();
  } else {
    shape_transform_.setIdentity();
  }
}

void DmpRunner::set_goal(const Eigen::Vector3d& goal_m) noexcept {
  goal_m_ = goal_m;
  update_shape_transform();
}

void DmpRunner::step(double dt_s) noexcept {
  const DmpConfig& c = dmp_->config();
  double act[kMaxBasis];
  const BasisSet::Band band = dmp_->basis().activations(state_.canonical_phase, act);
  const Dmp::Weights& w = dmp_->weights();
  Eigen::Vector3d shape = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    const double* col = w.col(a).data();
    double acc = 0.0;
    for (int i = band.first; i < band.last; ++i) acc += act[i] * col[i];
    shape[a] = acc;
  }
  const double k_spring = c.alpha_z * c.beta_z;
  const double x = state_.canonical_phase;
  const Eigen::Vector3d force = k_spring * (shape_transform_ * shape - (goal_m_ - start_m_) * x);
  const Eigen::Vector3d zdot =
      (c.alpha_z * (c.beta_z * (goal_m_ - state_.position_m) - z_) + force) / tau_s_;
  z_ += dt_s * zdot;
  state_.position_m += dt_s * z_ / tau_s_;
  state_.velocity_mps = z_ / tau_s_;
  state_.acceleration_mps2 = zdot / tau_s_;
  state_.time_s += dt_s;
  state_.canonical_phase = std::exp(-c.alpha_x * state_.time_s / tau_s_);
}

std::string to_json(const Dmp& dmp) {
  nlohmann::json j;
  const DmpConfig& c = dmp.config();
  j["formulation"] = "hoffmann2009";
  j["integrator"] = "symplectic_euler";
  j["phase"] = "analytic";
  j["shape_scaling"] = c.shape_scaling == ShapeScaling::similarity ? "similarity" : "none";
  j["basis_count"] = c.basis_count;
  j["alpha_z"] = c.alpha_z;
  j["beta_z"] = c.beta_z;
  j["alpha_x"] = c.alpha_x;
  j["basis_overlap"] = c.basis_overlap;
  j["centers"] = dmp.basis().centers();
  j["widths"] = dmp.basis().widths();
  nlohmann::json w = nlohmann::json::array();
  for (Eigen::Index i = 0; i < dmp.weights().rows(); ++i)
    w.push_back({dmp.weights()(i, 0), dmp.weights()(i, 1), dmp.weights()(i, 2)});
  j["weights_m"] = w;
  j["demo_start_m"] = {dmp.demo_start().x(), dmp.demo_start().y(), dmp.demo_start().z()};
  j["demo_goal_m"] = {dmp.demo_goal().x(), dmp.demo_goal().y(), dmp.demo_goal().z()};
  j["demo_tau_s"] = dmp.demo_tau();
  return j.dump();
}

std::vector<DmpState> rollout(const Dmp& dmp, const Eigen::Vector3d& start_m,
                              const Eigen::Vector3d& goal_m, double tau_s, double dt_s, int n_steps,
                              const Eigen::Vector3d& initial_velocity_mps) {
  if (n_steps < 0) throw std::invalid_argument("rollout: n_steps < 0");
  std::vector<DmpState> out;
  out.reserve(static_cast<std::size_t>(n_steps) + 1);
  DmpRunner runner(dmp, start_m, goal_m, tau_s, initial_velocity_mps);
  out.push_back(runner.state());
  for (int k = 0; k < n_steps; ++k) {
    runner.step(dt_s);
    out.push_back(runner.state());
  }
  // The first state's acceleration is the one applied in the first step.
  if (out.size() > 1) out.front().acceleration_mps2 = out[1].acceleration_mps2;
  return out;
}

}  // namespace datethin::motion
