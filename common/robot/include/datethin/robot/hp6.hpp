#pragma once
// HP6-class 6-DOF arm: standard DH kinematics (Corke's Robotics Toolbox mdl_motomanHP6), joint and
// speed limits in the controller's convention, damped-least-squares IK that reports failure.
//
// Conventions (docs/robot.md):
//   base frame: on the mounting surface, z up; DH frame 0 sits base_height_m above it.
//   controller angle q_ctrl and DH angle q_dh: q_dh = q_ctrl + dh_offset_rad, dh_offset = Corke's
//   q0, so the home pose is q_ctrl = 0 and every limit below is in q_ctrl.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "datethin/runtime/refusal.hpp"

namespace datethin::robot {

inline constexpr int kJointCount = 6;
using JointVector = Eigen::Matrix<double, kJointCount, 1>;
using Jacobian =
    Eigen::Matrix<double, 6, kJointCount>;  ///< rows: linear (m/rad), angular (rad/rad)

struct DhRow {
  double theta_rad;  ///< offset added to the joint angle
  double d_m;
  double a_m;
  double alpha_rad;
};

/// Corke, Robotics Toolbox, mdl_motomanHP6 (standard DH).
std::array<DhRow, kJointCount> hp6_dh_table();
/// Corke's home pose in DH angles: (0, -pi/2, 0, 0, -pi/2, 0).
JointVector hp6_dh_home();

struct JointLimits {
  JointVector lower_rad;
  JointVector upper_rad;
  bool contains(const JointVector& q_ctrl_rad, double tolerance_rad = 0.0) const noexcept;
  JointVector clamp(const JointVector& q_ctrl_rad) const noexcept;
  /// Name of the first violated joint (S, L, U, R, B, T) and by how much; empty if none.
  std::string first_violation(const JointVector& q_ctrl_rad) const;
};

/// Defaults from one public HP6 script (S +-170, L -90..155, U -175..255, R +-180, B -45..225,
/// T +-360 degrees, controller convention); not confirmed against Yaskawa documentation.
JointLimits hp6_default_joint_limits();
/// Defaults (deg/s): S 150, L 160, U 170, R 300, B 300, T 400: catalogue-class HP6 values,
/// unconfirmed.
JointVector hp6_default_speed_limits();

struct Hp6Config {
  double base_height_m = 0.45;  ///< DH frame 0 above the mounting surface (documented estimate)
  JointVector dh_offset_rad = hp6_dh_home();  ///< q_dh = q_ctrl + dh_offset
  JointLimits joint_limits = hp6_default_joint_limits();
  JointVector speed_limit_radps = hp6_default_speed_limits();
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();  ///< flange -> tool point
};

struct IkOptions {
  double position_tolerance_m = 1e-6;
  double orientation_tolerance_rad = 1e-5;
  int max_iterations = 200;
  double damping = 0.01;      ///< lambda in (J J^T + lambda^2 I)
  double max_step_rad = 0.2;  ///< per-iteration joint step bound
  int random_seeds = 8;       ///< extra seeds after the caller's seed and home
  bool try_home_seed = true;  ///< false for tracking: never jump to another IK branch
};

struct IkSolution {
  JointVector joint_position_rad = JointVector::Zero();  ///< controller convention
  double position_error_m = 0.0;
  double orientation_error_rad = 0.0;
  int iterations = 0;
};

class Hp6Kinematics {
 public:
  explicit Hp6Kinematics(Hp6Config config = {});

  const Hp6Config& config() const noexcept { return config_; }
  JointVector home() const noexcept { return JointVector::Zero(); }

  JointVector to_dh(const JointVector& q_ctrl_rad) const noexcept {
    return q_ctrl_rad + config_.dh_offset_rad;
  }
  JointVector from_dh(const JointVector& q_dh_rad) const noexcept {
    return q_dh_rad - config_.dh_offset_rad;
  }

  /// Tool pose in the base frame for controller joint angles.
  Eigen::Isometry3d forward(const JointVector& q_ctrl_rad) const noexcept;
  /// Frames 0..6 (base, after joint 1, ..., flange; tool not applied) in the base frame.
  std::array<Eigen::Isometry3d, kJointCount + 1> frames(
      const JointVector& q_ctrl_rad) const noexcept;
  /// Geometric Jacobian of the tool point, base frame (same in both angle conventions: sign +1).
  Jacobian jacobian(const JointVector& q_ctrl_rad) const noexcept;

  /// Position-only IK. Seeds: seed_rad, home, then options.random_seeds draws from rng (if given).
  /// The refusal (Stage::robot): the target is not finite, or unreachable within the joint limits
  /// (the best residual in its reason).
  runtime::Result<IkSolution> solve_position(const Eigen::Vector3d& target_m,
                                             const JointVector& seed_rad,
                                             const IkOptions& options = {},
                                             std::mt19937_64* rng = nullptr) const;
  /// Position + tool orientation IK.
  runtime::Result<IkSolution> solve_pose(const Eigen::Isometry3d& target,
                                         const JointVector& seed_rad, const IkOptions& options = {},
                                         std::mt19937_64* rng = nullptr) const;

 private:
  // One seed's descent: where it ended, and whether that is within the tolerances.
  struct Descent {
    IkSolution solution;
    bool converged = false;
  };
  runtime::Result<IkSolution> solve(const Eigen::Vector3d& target_m,
                                    const Eigen::Matrix3d* target_rotation,
                                    const JointVector& seed_rad, const IkOptions& options,
                                    std::mt19937_64* rng) const;
  Descent solve_from(const Eigen::Vector3d& target_m, const Eigen::Matrix3d* target_rotation,
                     JointVector q, const IkOptions& options) const;

  Hp6Config config_;
  std::array<DhRow, kJointCount> dh_;
};

}  // namespace datethin::robot
