#pragma once
// Discrete DMP, first-order form (DESIGN 4.0), three Cartesian axes on one shared phase.
//   tau z' = alpha_z (beta_z (g - y) - z) - K (g - y0) x + K M s(x),   K = alpha_z beta_z
//   tau y' = z,   tau x' = -alpha_x x  (solved analytically: x(t) = exp(-alpha_x t / tau))
//   s(x)   = x * sum_i psi_i(x) w_i / sum_i psi_i(x),   psi_i(x) = exp(-h_i (x - c_i)^2)
// This is the Hoffmann/Pastor 2009 formulation written in the DESIGN's f(x) slot: nothing divides
// by (g - y0), so goal == start stays finite and keeps the demonstrated shape. M is a 3x3 shape
// transform (identity, or the similarity carrying the demo start->goal onto the new one, see
// ShapeScaling). Integrator: semi-implicit (symplectic) Euler; fitting inverts exactly this
// discretisation.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <string>
#include <vector>

namespace datethin::motion {

/// How the learned shape follows a new start/goal.
enum class ShapeScaling {
  none,        ///< M = I: pure Hoffmann 2009; shape kept in metres, translation invariant.
  similarity,  ///< M = s R from the demo start->goal vector to the new one (scale and rotation
               ///< invariant).
};

struct DmpConfig {
  int basis_count = 50;
  double alpha_z = 25.0;
  double beta_z = 25.0 / 4.0;   ///< critical damping: alpha_z / 4
  double alpha_x = 25.0 / 3.0;  ///< phase at t = tau is exp(-alpha_x) ~ 2.4e-4
  double basis_overlap = 0.8;   ///< height at which neighbouring Gaussians cross, in (0, 1)
  ShapeScaling shape_scaling = ShapeScaling::none;
};

/// Kinematic state of the three transformation systems and the phase.
struct DmpState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();       ///< y' = z / tau
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();  ///< y'' = z' / tau of the last step
  double time_s = 0.0;
  double canonical_phase = 1.0;
};

/// Fixed basis: centres equally spaced in time over [0, tau]; neighbours cross at height `overlap`.
class BasisSet {
 public:
  BasisSet() = default;
  BasisSet(int basis_count, double alpha_x, double overlap = 0.5);

  int size() const noexcept { return static_cast<int>(centers_.size()); }
  const std::vector<double>& centers() const noexcept { return centers_; }
  const std::vector<double>& widths() const noexcept { return widths_; }

  /// Contiguous band [first, last) of basis functions whose weight is not negligible.
  struct Band {
    int first = 0;
    int last = 0;
  };

  /// Writes x * psi_i(x) / sum psi into out[i] for i in the returned band (other entries
  /// untouched). Stabilised by the largest term; terms below 1e-12 of it are dropped, so only the
  /// basis functions near the phase (~13 of 50) cost an exp(). No allocation.
  Band activations(double canonical_phase, double* out) const noexcept;
  /// Same, dense: out[0..size) with zeros outside the band.
  void activations_dense(double canonical_phase, double* out) const noexcept;

 private:
  std::vector<double> centers_;
  std::vector<double> widths_;  ///< h_i in exp(-h_i (x - c_i)^2)
  double alpha_x_ = 1.0;
};

/// A learned DMP: weights in metres (shape space), plus the demo's start/goal/duration.
class Dmp {
 public:
  using Weights = Eigen::Matrix<double, Eigen::Dynamic, 3>;

  Dmp() = default;
  Dmp(const DmpConfig& config, Weights weights, const Eigen::Vector3d& demo_start_m,
      const Eigen::Vector3d& demo_goal_m, double demo_tau_s);

  /// Least-squares fit to a uniformly sampled demo (positions at t_k = k dt, k = 0..n-1, demo at
  /// rest at t=0). Targets come from inverting the integrator, so only basis approximation error
  /// remains.
  static Dmp fit(const DmpConfig& config, const std::vector<Eigen::Vector3d>& positions_m,
                 double dt_s);

  const DmpConfig& config() const noexcept { return config_; }
  const BasisSet& basis() const noexcept { return basis_; }
  const Weights& weights() const noexcept { return weights_; }
  const Eigen::Vector3d& demo_start() const noexcept { return demo_start_m_; }
  const Eigen::Vector3d& demo_goal() const noexcept { return demo_goal_m_; }
  double demo_tau() const noexcept { return demo_tau_s_; }

 private:
  DmpConfig config_{};
  BasisSet basis_{};
  Weights weights_{};
  Eigen::Vector3d demo_start_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d demo_goal_m_ = Eigen::Vector3d::Zero();
  double demo_tau_s_ = 1.0;
};

/// One execution of a Dmp towards a goal: owns the state, steps without allocating.
/// Keeps a pointer to the Dmp, which must outlive the runner.
class DmpRunner {
 public:
  static constexpr int kMaxBasis = 256;

  /// Starts at start_m with initial_velocity_mps (re-planning passes the arm's current velocity).
  DmpRunner(const Dmp& dmp, const Eigen::Vector3d& start_m, const Eigen::Vector3d& goal_m,
            double tau_s, const Eigen::Vector3d& initial_velocity_mps = Eigen::Vector3d::Zero());

  /// Advances by dt_s (symplectic Euler; phase analytical). noexcept, no heap use.
  void step(double dt_s) noexcept;

  /// Moves the attractor mid-motion; state (position, velocity, phase) is untouched, so both stay
  /// continuous.
  void set_goal(const Eigen::Vector3d& goal_m) noexcept;

  const DmpState& state() const noexcept { return state_; }
  const Eigen::Vector3d& goal() const noexcept { return goal_m_; }
  const Eigen::Vector3d& start() const noexcept { return start_m_; }
  double tau() const noexcept { return tau_s_; }
  const Eigen::Matrix3d& shape_transform() const noexcept { return shape_transform_; }

 private:
  void update_shape_transform() noexcept;

  const Dmp* dmp_;
  Eigen::Vector3d start_m_;
  Eigen::Vector3d goal_m_;
  double tau_s_;
  Eigen::Vector3d z_;  ///< scaled velocity z = tau y'
  Eigen::Matrix3d shape_transform_ = Eigen::Matrix3d::Identity();
  DmpState state_{};
};

/// Formulation, constants, basis, weights and demo data as JSON (formulation "hoffmann2009",
/// integrator "symplectic_euler"): what a consumer needs to re-run the DMP independently.
std::string to_json(const Dmp& dmp);

/// Full rollout: n_steps steps of dt_s, the start state included (n_steps + 1 states).
std::vector<DmpState> rollout(
    const Dmp& dmp, const Eigen::Vector3d& start_m, const Eigen::Vector3d& goal_m, double tau_s,
    double dt_s, int n_steps,
    const Eigen::Vector3d& initial_velocity_mps = Eigen::Vector3d::Zero());

}  // namespace datethin::motion
