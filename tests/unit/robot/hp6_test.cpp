#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "datethin/robot/hp6.hpp"

namespace datethin::robot {
namespace {

JointVector random_joints(const JointLimits& lim, std::mt19937_64& rng, double margin_rad = 0.0) {
  JointVector q;
  for (int i = 0; i < kJointCount; ++i) {
    std::uniform_real_distribution<double> d(lim.lower_rad[i] + margin_rad,
                                             lim.upper_rad[i] - margin_rad);
    q[i] = d(rng);
  }
  return q;
}

TEST(RobotHp6, HomeIsControllerZeroAndInsideLimits) {
  const Hp6Kinematics k;
  EXPECT_TRUE(k.config().joint_limits.contains(k.home()));
  EXPECT_TRUE(k.to_dh(k.home()).isApprox(hp6_dh_home()));
  // Read naively as controller angles, the DH home would violate B's range (documented reason for
  // the offsets).
  EXPECT_THAT(k.config().joint_limits.first_violation(hp6_dh_home()),
              testing::HasSubstr("joint B"));
}

TEST(RobotHp6, HomePoseGeometry) {
  const Hp6Kinematics k;
  const Eigen::Isometry3d home = k.forward(k.home());
  // Upper arm vertical, forearm horizontal, flange pointing down (docs/robot.md).
  EXPECT_LT(
      (home.translation() - Eigen::Vector3d(0.15 + 0.635, 0.0, 0.45 + 0.57 + 0.155 - 0.095)).norm(),
      1e-12);
  EXPECT_LT((home.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
}

TEST(RobotHp6, JacobianMatchesFiniteDifferences) {
  const Hp6Kinematics k;
  std::mt19937_64 rng(7);
  for (int n = 0; n < 20; ++n) {
    const JointVector q = random_joints(k.config().joint_limits, rng, 0.01);
    const Jacobian j = k.jacobian(q);
    const double h = 1e-7;
    for (int i = 0; i < kJointCount; ++i) {
      JointVector qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Vector3d dp =
          (k.forward(qp).translation() - k.forward(qm).translation()) / (2 * h);
      EXPECT_LT((dp - j.block<3, 1>(0, i)).norm(), 1e-6);
      const Eigen::AngleAxisd dr(k.forward(qp).linear() * k.forward(qm).linear().transpose());
      EXPECT_LT((dr.angle() * dr.axis() / (2 * h) - j.block<3, 1>(3, i)).norm(), 1e-6);
    }
  }
}

TEST(RobotHp6, FkOfIkReproducesRandomReachableTargets) {
  const Hp6Kinematics k;
  std::mt19937_64 rng(42);
  int solved = 0;
  const int trials = 300;
  for (int n = 0; n < trials; ++n) {
    const Eigen::Vector3d target =
        k.forward(random_joints(k.config().joint_limits, rng)).translation();
    const auto r = k.solve_position(target, k.home(), IkOptions{}, &rng);
    if (!r.ok()) continue;
    ++solved;
    EXPECT_LT((k.forward(r->joint_position_rad).translation() - target).norm(), 1e-6);
    EXPECT_TRUE(k.config().joint_limits.contains(r->joint_position_rad))
        << k.config().joint_limits.first_violation(r->joint_position_rad);
  }
  EXPECT_GE(solved, trials * 97 / 100);
}

TEST(RobotHp6, FkOfIkReproducesRandomReachablePoses) {
  const Hp6Kinematics k;
  std::mt19937_64 rng(3);
  int solved = 0;
  const int trials = 200;
  for (int n = 0; n < trials; ++n) {
    const Eigen::Isometry3d target = k.forward(random_joints(k.config().joint_limits, rng));
    const auto r = k.solve_pose(target, k.home(), IkOptions{}, &rng);
    if (!r.ok()) continue;
    ++solved;
    const Eigen::Isometry3d got = k.forward(r->joint_position_rad);
    EXPECT_LT((got.translation() - target.translation()).norm(), 1e-6);
    EXPECT_LT(Eigen::AngleAxisd(got.linear() * target.linear().transpose()).angle(), 1e-5);
    EXPECT_TRUE(k.config().joint_limits.contains(r->joint_position_rad));
  }
  EXPECT_GE(solved, trials * 90 / 100);
}

TEST(RobotHp6, UnreachableTargetsAreRefused) {
  const Hp6Kinematics k;
  std::mt19937_64 rng(1);
  for (const Eigen::Vector3d& t : {Eigen::Vector3d(2.0, 0.0, 1.0), Eigen::Vector3d(0.0, 0.0, 3.0),
                                   Eigen::Vector3d(-1.2, 1.2, 0.45)}) {
    const auto r = k.solve_position(t, k.home(), IkOptions{}, &rng);
    ASSERT_FALSE(r.ok()) << t.transpose();
    EXPECT_EQ(r.refusal().stage(), datethin::runtime::Stage::robot);
    EXPECT_EQ(r.refusal().code(), datethin::runtime::RefusalCode::unreachable);
    EXPECT_THAT(r.refusal().reason(), testing::HasSubstr("unreachable"));
    // The best residual is in the reason.
    const std::string& reason = r.refusal().reason();
    const std::size_t at = reason.find("best residual ");
    ASSERT_NE(at, std::string::npos) << reason;
    EXPECT_GT(std::stod(reason.substr(at + 14)), 0.01) << reason;
  }
  const auto nan = k.solve_position(Eigen::Vector3d(std::nan(""), 0, 0), k.home());
  ASSERT_FALSE(nan.ok());
  EXPECT_EQ(nan.refusal().code(), datethin::runtime::RefusalCode::invalid_input);
}

TEST(RobotHp6, TightLimitsMakeOtherwiseReachableTargetsFail) {
  // Limits are enforced inside the solver: with S locked to [0, 10] deg a target behind the robot
  // fails.
  Hp6Config c;
  c.joint_limits.lower_rad[0] = 0.0;
  c.joint_limits.upper_rad[0] = 10.0 * M_PI / 180.0;
  const Hp6Kinematics tight(c);
  const Hp6Kinematics free_arm;
  const Eigen::Vector3d behind(-0.7, -0.3, 0.9);
  std::mt19937_64 rng(5);
  EXPECT_TRUE(free_arm.solve_position(behind, free_arm.home(), IkOptions{}, &rng).ok());
  const auto r = tight.solve_position(behind, tight.home(), IkOptions{}, &rng);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.refusal().reason(), testing::HasSubstr("no solution within joint limits"))
      << r.refusal().reason();
}

TEST(RobotHp6, DefaultLimitsAreTheDocumentedDegrees) {
  const JointLimits l = hp6_default_joint_limits();
  const double d = M_PI / 180.0;
  EXPECT_NEAR(l.lower_rad[1], -90 * d, 1e-12);
  EXPECT_NEAR(l.upper_rad[2], 255 * d, 1e-12);
  EXPECT_NEAR(l.lower_rad[4], -45 * d, 1e-12);
  EXPECT_NEAR(l.upper_rad[5], 360 * d, 1e-12);
  EXPECT_TRUE((hp6_default_speed_limits().array() > 0.0).all());
}

}  // namespace
}  // namespace datethin::robot
