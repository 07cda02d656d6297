// Parity with an independent implementation: tests/unit/motion/reference_dmp.py (plain Python)
// re-runs the DMP from the exported JSON; the C++ rollout must agree.
#include "datethin/test_support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "datethin/motion/dmp.hpp"
#include "test_support.hpp"

namespace datethin::motion {
namespace {

constexpr const char* kPython = "/usr/bin/python3";

struct Run {
  Eigen::Vector3d start_m, goal_m, v0_mps;
  double tau_s, dt_s;
  int steps;
};

std::string vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(17);
  s << '[' << v.x() << ',' << v.y() << ',' << v.z() << ']';
  return s.str();
}

std::vector<std::array<double, 7>> run_reference(const Dmp& dmp, const Run& r) {
  const datethin::test_support::TempDir dir("datethin-reference");
  const auto params = dir / "params.json", req = dir / "run.json", out = dir / "out.csv";
  std::ofstream(params) << to_json(dmp);
  {
    std::ofstream f(req);
    f.precision(17);
    f << "{\"start_m\":" << vec(r.start_m) << ",\"goal_m\":" << vec(r.goal_m)
      << ",\"initial_velocity_mps\":" << vec(r.v0_mps) << ",\"tau_s\":" << r.tau_s
      << ",\"dt_s\":" << r.dt_s << ",\"steps\":" << r.steps << "}";
  }
  const std::string cmd = std::string(kPython) + " " + DATETHIN_REFERENCE_DMP_PY + " " +
                          params.string() + " " + req.string() + " " + out.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::vector<std::array<double, 7>> rows;
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::array<double, 7> row{};
    std::stringstream ss(line);
    std::string cell;
    for (double& v : row) {
      std::getline(ss, cell, ',');
      v = std::stod(cell);
    }
    rows.push_back(row);
  }
  return rows;
}

void expect_parity(const Dmp& dmp, const Run& r) {
  const auto ref = run_reference(dmp, r);
  const auto cpp = rollout(dmp, r.start_m, r.goal_m, r.tau_s, r.dt_s, r.steps, r.v0_mps);
  ASSERT_EQ(ref.size(), cpp.size());
  double worst_p = 0.0, worst_v = 0.0;
  for (std::size_t k = 0; k < cpp.size(); ++k) {
    worst_p = std::max(
        worst_p, (cpp[k].position_m - Eigen::Vector3d(ref[k][1], ref[k][2], ref[k][3])).norm());
    worst_v = std::max(
        worst_v, (cpp[k].velocity_mps - Eigen::Vector3d(ref[k][4], ref[k][5], ref[k][6])).norm());
  }
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_v, 1e-8);
  // The comparison is sensitive: a perturbed weight shows up well above the tolerance.
  Dmp::Weights w = dmp.weights();
  w(dmp.config().basis_count / 3, 1) += 1e-3;
  const Dmp perturbed(dmp.config(), w, dmp.demo_start(), dmp.demo_goal(), dmp.demo_tau());
  const auto cpp2 = rollout(perturbed, r.start_m, r.goal_m, r.tau_s, r.dt_s, r.steps, r.v0_mps);
  double diff = 0.0;
  for (std::size_t k = 0; k < cpp2.size(); ++k)
    diff = std::max(diff,
                    (cpp2[k].position_m - Eigen::Vector3d(ref[k][1], ref[k][2], ref[k][3])).norm());
  EXPECT_GT(diff, 1e-7);
}

class MotionReference : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access(kPython, X_OK) != 0) GTEST_SKIP() << kPython << " not available";
  }
  const Eigen::Vector3d a{0.5, 0.0, 1.0};
  const Eigen::Vector3d b{0.9, 0.2, 1.5};
  const std::vector<Eigen::Vector3d> demo = test::bump_demo(1000, a, b);
};

TEST_F(MotionReference, HoffmannFormMatches) {
  const Dmp dmp = Dmp::fit(DmpConfig{}, demo, 2.0 / 999.0);
  expect_parity(
      dmp, {a, b + Eigen::Vector3d(0.1, -0.2, 0.05), Eigen::Vector3d::Zero(), 1.5, 0.004, 500});
}

TEST_F(MotionReference, SimilarityScalingWithInitialVelocityMatches) {
  DmpConfig c;
  c.shape_scaling = ShapeScaling::similarity;
  c.basis_count = 30;
  const Dmp dmp = Dmp::fit(c, demo, 2.0 / 999.0);
  expect_parity(dmp, {a + Eigen::Vector3d(0.1, 0.1, 0.0), Eigen::Vector3d(0.3, 0.6, 1.1),
                      Eigen::Vector3d(0.2, -0.1, 0.3), 2.5, 0.01, 300});
}

TEST_F(MotionReference, GoalEqualsStartMatches) {
  const Dmp dmp = Dmp::fit(DmpConfig{}, demo, 2.0 / 999.0);
  expect_parity(dmp, {a, a, Eigen::Vector3d::Zero(), 2.0, 0.01, 300});
}

}  // namespace
}  // namespace datethin::motion
