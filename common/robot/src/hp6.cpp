#include "datethin/robot/hp6.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>

namespace datethin::robot {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double deg(double d) {
  return d * kPi / 180.0;
}
constexpr const char* kJointNames[kJointCount] = {"S", "L", "U", "R", "B", "T"};

Eigen::Isometry3d dh_transform(const DhRow& row, double q_dh) {
  const double th = q_dh + row.theta_rad;
  const double ct = std::cos(th), st = std::sin(th);
  const double ca = std::cos(row.alpha_rad), sa = std::sin(row.alpha_rad);
  Eigen::Matrix4d m;
  m << ct, -st * ca, st * sa, row.a_m * ct, st, ct * ca, -ct * sa, row.a_m * st, 0.0, sa, ca,
      row.d_m, 0.0, 0.0, 0.0, 1.0;
  Eigen::Isometry3d t;
  t.matrix() = m;
  return t;
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current) {
  const Eigen::AngleAxisd aa(target * current.transpose());
  return aa.angle() * aa.axis();
}
}  // namespace

std::array<DhRow, kJointCount> hp6_dh_table() {
  return {{{0.0, 0.0, 0.15, -kPi / 2},
           {0.0, 0.0, 0.57, -kPi},
           {0.0, 0.0, 0.155, -kPi / 2},
           {0.0, -0.635, 0.0, kPi / 2},
           {0.0, 0.0, 0.0, -kPi / 2},
           {0.0, -0.095, 0.0, kPi}}};
}

JointVector hp6_dh_home() {
  JointVector q;
  q << 0.0, -kPi / 2, 0.0, 0.0, -kPi / 2, 0.0;
  return q;
}

JointLimits hp6_default_joint_limits() {
  JointLimits l;
  l.lower_rad << deg(-170), deg(-90), deg(-175), deg(-180), deg(-45), deg(-360);
  l.upper_rad << deg(170), deg(155), deg(255), deg(180), deg(225), deg(360);
  return l;
}

JointVector hp6_default_speed_limits() {
  JointVector v;
  v << deg(150), deg(160), deg(170), deg(300), deg(300), deg(400);
  return v;
}

bool JointLimits::contains(const JointVector& q, double tolerance_rad) const noexcept {
  return ((q.array() >= lower_rad.array() - tolerance_rad) &&
          (q.array() <= upper_rad.array() + tolerance_rad))
      .all();
}

JointVector JointLimits::clamp(const JointVector& q) const noexcept {
  return q.cwiseMax(lower_rad).cwiseMin(upper_rad);
}

std::string JointLimits::first_violation(const JointVector& q) const {
  char buf[160];
  for (int i = 0; i < kJointCount; ++i) {
    if (!(q[i] >= lower_rad[i] && q[i] <= upper_rad[i])) {
      std::snprintf(buf, sizeof buf, "joint %s at %.2f deg outside [%.1f, %.1f] deg",
                    kJointNames[i], q[i] * 180.0 / kPi, lower_rad[i] * 180.0 / kPi,
                    upper_rad[i] * 180.0 / kPi);
      return buf;
    }
  }
  return {};
}

Hp6Kinematics::Hp6Kinematics(Hp6Config config) : config_(std::move(config)), dh_(hp6_dh_table()) {}

std::array<Eigen::Isometry3d, kJointCount + 1> Hp6Kinematics::frames(
    const JointVector& q_ctrl) const noexcept {
  const JointVector q = to_dh(q_ctrl);
  std::array<Eigen::Isometry3d, kJointCount + 1> f;
  f[0] = Eigen::Isometry3d::Identity();
  f[0].translation() = Eigen::Vector3d(0.0, 0.0, config_.base_height_m);
  for (int i = 0; i < kJointCount; ++i)
    f[static_cast<std::size_t>(i) + 1] =
        f[static_cast<std::size_t>(i)] * dh_transform(dh_[static_cast<std::size_t>(i)], q[i]);
  return f;
}

Eigen::Isometry3d Hp6Kinematics::forward(const JointVector& q_ctrl) const noexcept {
  return frames(q_ctrl)[kJointCount] * config_.tool;
}

Jacobian Hp6Kinematics::jacobian(const JointVector& q_ctrl) const noexcept {
  const auto f = frames(q_ctrl);
  const Eigen::Vector3d p_tool = (f[kJointCount] * config_.tool).translation();
  Jacobian j;
  for (int i = 0; i < kJointCount; ++i) {
    const auto& fi = f[static_cast<std::size_t>(i)];  // joint i+1 rotates about z of frame i
    const Eigen::Vector3d z = fi.linear().col(2);
    j.block<3, 1>(0, i) = z.cross(p_tool - fi.translation());
    j.block<3, 1>(3, i) = z;
  }
  return j;
}

Hp6Kinematics::Descent Hp6Kinematics::solve_from(const Eigen::Vector3d& target_m,
                                                 const Eigen::Matrix3d* target_rotation,
                                                 JointVector q, const IkOptions& o) const {
  Descent d;
  IkSolution& r = d.solution;
  const JointLimits& lim = config_.joint_limits;
  q = lim.clamp(q);
  const double lambda2 = o.damping * o.damping;
  for (int it = 0; it <= o.max_iterations; ++it) {
    const Eigen::Isometry3d pose = forward(q);
    const Eigen::Vector3d e_pos = target_m - pose.translation();
    Eigen::Vector3d e_rot = Eigen::Vector3d::Zero();
    if (target_rotation != nullptr) e_rot = rotation_error(*target_rotation, pose.linear());
    r.iterations = it;
    r.position_error_m = e_pos.norm();
    r.orientation_error_rad = e_rot.norm();
    r.joint_position_rad = q;
    if (r.position_error_m <= o.position_tolerance_m &&
        (target_rotation == nullptr || r.orientation_error_rad <= o.orientation_tolerance_rad)) {
      d.converged = true;
      return d;
    }
    if (it == o.max_iterations) break;
    const Jacobian j = jacobian(q);
    JointVector dq;
    if (target_rotation == nullptr) {
      const Eigen::Matrix<double, 3, kJointCount> jp = j.topRows<3>();
      const Eigen::Matrix3d a = jp * jp.transpose() + lambda2 * Eigen::Matrix3d::Identity();
      dq = jp.transpose() * a.ldlt().solve(e_pos);
    } else {
      Eigen::Matrix<double, 6, 1> e;
      e << e_pos, e_rot;
      const Eigen::Matrix<double, 6, 6> a =
          j * j.transpose() + lambda2 * Eigen::Matrix<double, 6, 6>::Identity();
      dq = j.transpose() * a.ldlt().solve(e);
    }
    const double n = dq.cwiseAbs().maxCoeff();
    if (n > o.max_step_rad) dq *= o.max_step_rad / n;
    q = lim.clamp(q + dq);  // joint-limit handling: project back into the box each iteration
  }
  return d;
}

runtime::Result<IkSolution> Hp6Kinematics::solve(const Eigen::Vector3d& target_m,
                                                 const Eigen::Matrix3d* target_rotation,
                                                 const JointVector& seed, const IkOptions& o,
                                                 std::mt19937_64* rng) const {
  if (!target_m.allFinite() || (target_rotation != nullptr && !target_rotation->allFinite())) {
    return runtime::Refusal(runtime::Stage::robot, runtime::RefusalCode::invalid_input,
                            "target is not finite");
  }
  IkSolution best;
  best.position_error_m = 1e300;
  const JointLimits& lim = config_.joint_limits;
  std::vector<JointVector> seeds{seed.allFinite() ? seed : home()};
  if (o.try_home_seed) seeds.push_back(home());
  if (rng != nullptr) {
    for (int s = 0; s < o.random_seeds; ++s) {
      JointVector q;
      for (int i = 0; i < kJointCount; ++i) {
        std::uniform_real_distribution<double> d(lim.lower_rad[i], lim.upper_rad[i]);
        q[i] = d(*rng);
      }
      seeds.push_back(q);
    }
  }
  int total_iterations = 0;
  for (const JointVector& s : seeds) {
    const Descent descent = solve_from(target_m, target_rotation, s, o);
    IkSolution r = descent.solution;
    total_iterations += r.iterations;
    // Independent check: the result must reproduce the target through FK and sit inside the limits.
    if (descent.converged && lim.contains(r.joint_position_rad)) {
      r.iterations = total_iterations;
      return r;
    }
    if (r.position_error_m + r.orientation_error_rad <
        best.position_error_m + best.orientation_error_rad)
      best = r;
  }
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "no solution within joint limits from %zu seeds (best residual %.4f m, %.4f rad): "
                "target unreachable",
                seeds.size(), best.position_error_m, best.orientation_error_rad);
  return runtime::Refusal(runtime::Stage::robot, runtime::RefusalCode::unreachable, buf);
}

runtime::Result<IkSolution> Hp6Kinematics::solve_position(const Eigen::Vector3d& target_m,
                                                          const JointVector& seed,
                                                          const IkOptions& o,
                                                          std::mt19937_64* rng) const {
  return solve(target_m, nullptr, seed, o, rng);
}

runtime::Result<IkSolution> Hp6Kinematics::solve_pose(const Eigen::Isometry3d& target,
                                                      const JointVector& seed, const IkOptions& o,
                                                      std::mt19937_64* rng) const {
  const Eigen::Matrix3d rot = target.linear();
  return solve(target.translation(), &rot, seed, o, rng);
}

}  // namespace datethin::robot
