#include "datethin/test_support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "datethin/motion/offline_plan.hpp"
#include "datethin/motion/safety.hpp"
#include "datethin/motion/similarity.hpp"
#include "datethin/motion/tdmp.hpp"
#include "test_support.hpp"

namespace datethin::motion {
namespace {

const std::string kDataDir = DATETHIN_MOTION_DATA_DIR;

// One directory for this binary's files, removed when it ends.
const datethin::test_support::TempDir& temp_dir() {
  static const datethin::test_support::TempDir dir("datethin-motion-test");
  return dir;
}
std::string temp_path(const std::string& name) {
  return (temp_dir() / name).string();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string load_error_of(const std::string& text) {
  const std::string path = temp_path("bad.csv");
  write_file(path, text);
  try {
    (void)load_typical_trajectory(path);
  } catch (const TypicalTrajectoryError& e) {
    std::filesystem::remove(path);
    return e.what();
  }
  std::filesystem::remove(path);
  return {};
}

TEST(MotionTypicalTrajectory, ShippedFilesLoad) {
  const TypicalTrajectory approach = load_typical_trajectory(kDataDir + "/thinning_approach.csv");
  EXPECT_EQ(approach.size(), 1000u);
  EXPECT_TRUE(approach.is_uniform());
  EXPECT_GT(approach.goal().z(), approach.start().z());  // rises into the canopy
  const TypicalTrajectory throw_demo = load_typical_trajectory(kDataDir + "/throw.csv");
  EXPECT_NEAR(throw_demo.duration_s(), 5.0, 1e-9);
  EXPECT_LT(throw_demo.start().head<2>().norm(), 0.4);  // close to the base
  EXPECT_LT(throw_demo.start().z(), 0.2);               // and low
}

TEST(MotionTypicalTrajectory, LoadErrorsNameFileAndProblem) {
  EXPECT_THAT(load_error_of(""), testing::HasSubstr("header"));
  EXPECT_THAT(load_error_of("a,b,c\n0,0,0,0\n"), testing::HasSubstr("expected header"));
  const std::string e1 = load_error_of("t,x,y,z\n0,0,0,0\n0.1,0,zz,0\n0.2,0,0,0\n");
  EXPECT_THAT(e1, testing::HasSubstr("bad.csv:3")) << e1;
  EXPECT_THAT(e1, testing::HasSubstr("not a number")) << e1;
  EXPECT_THAT(load_error_of("t,x,y,z\n0,0,0,0\n0.1,0,0\n0.2,0,0,0\n"),
              testing::HasSubstr("expected 4 columns"));
  EXPECT_THAT(load_error_of("t,x,y,z\n0,0,0,0\n0.1,0,0,0\n0.1,0,0,0\n"),
              testing::HasSubstr("strictly increasing"));
  EXPECT_THAT(load_error_of("t,x,y,z\n0,0,0,0\n0.1,0,0,nan\n0.2,0,0,0\n"),
              testing::HasSubstr("non-finite"));
  EXPECT_THAT(load_error_of("t,x,y,z\n0,0,0,0\n"), testing::HasSubstr("at least 3"));
  try {
    (void)load_typical_trajectory("/nonexistent/typical.csv");
    FAIL() << "no throw";
  } catch (const TypicalTrajectoryError& e) {
    EXPECT_THAT(std::string(e.what()), testing::HasSubstr("/nonexistent/typical.csv"));
  }
}

TEST(MotionTypicalTrajectory, TruncatedAndOutlandishFilesNameTheLine) {
  // A file cut in the middle of a line: the short last row is named.
  const std::string e1 = load_error_of("t,x,y,z\n0,0,0,0\n0.1,0,0,0\n0.2,0.1,0.");
  EXPECT_THAT(e1, testing::HasSubstr("bad.csv:4")) << e1;
  EXPECT_THAT(e1, testing::HasSubstr("expected 4 columns, found 3")) << e1;
  // Values whose differences overflow (resampling made NaN of them): refused with the unit.
  const std::string e2 = load_error_of("t,x,y,z\n-1e308,0,0,0\n0,0,0,0\n1e308,0,0,0\n");
  EXPECT_THAT(e2, testing::HasSubstr("bad.csv:2: column 1 = -1e308 is beyond +-1000000 s")) << e2;
  const std::string e3 = load_error_of("t,x,y,z\n0,0,0,0\n1,1e308,0,0\n2,-1e308,0,0\n");
  EXPECT_THAT(e3,
              testing::HasSubstr("bad.csv:3: column 2 = 1e308 is beyond +-1000 m (wrong units?)"))
      << e3;
  // Millimetres instead of metres are still inside the bounds: no false alarm on plausible data.
  EXPECT_EQ(load_error_of("t,x,y,z\n0,0,0,0\n1,500,0,0\n2,900,0,0\n"), "");
  // A directory where the file should be.
  const std::string dir = temp_path("a_directory.csv");
  std::filesystem::create_directories(dir);
  try {
    (void)load_typical_trajectory(dir);
    ADD_FAILURE() << "loaded a directory";
  } catch (const TypicalTrajectoryError& e) {
    EXPECT_THAT(std::string(e.what()), testing::HasSubstr(dir + ": is a directory")) << e.what();
  }
  std::filesystem::remove(dir);
  // Binary junk.
  EXPECT_THAT(load_error_of(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16)),
              testing::HasSubstr("expected header"));
}

TEST(MotionTypicalTrajectory, NonUniformIsResampled) {
  const TypicalTrajectory t =
      parse_typical_trajectory("t,x,y,z\n0,0,0,0\n0.1,1,0,0\n0.3,3,0,0\n0.4,4,0,0\n", "mem");
  EXPECT_FALSE(t.is_uniform());
  const TypicalTrajectory u = t.resampled_uniform(5);
  EXPECT_TRUE(u.is_uniform());
  EXPECT_NEAR(u.position_m[2].x(), 2.0, 1e-12);
  EXPECT_NEAR(u.position_m[4].x(), 4.0, 1e-12);
}

TEST(MotionSimilarity, CarriesStartAndGoalAndHandlesDegenerateCases) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(1, 1, 1), d(1, 1, 3);
  const Similarity s = similarity_for(a, b, c, d);
  EXPECT_LT((s.apply(a) - c).norm(), 1e-12);
  EXPECT_LT((s.apply(b) - d).norm(), 1e-12);
  EXPECT_NEAR(s.scale, 2.0, 1e-12);
  // Antiparallel: a proper rotation, still maps the goal.
  const Similarity anti = similarity_for(a, b, c, c - Eigen::Vector3d(0.5, 0, 0));
  EXPECT_LT((anti.apply(b) - (c - Eigen::Vector3d(0.5, 0, 0))).norm(), 1e-12);
  EXPECT_NEAR(anti.rotation.determinant(), 1.0, 1e-12);
  // New start == goal: collapses (scale 0); demo start == goal: translation only.
  EXPECT_EQ(similarity_for(a, b, c, c).scale, 0.0);
  const Similarity tr = similarity_for(a, a, c, d);
  EXPECT_EQ(tr.scale, 1.0);
  EXPECT_TRUE(tr.rotation.isIdentity());
}

TEST(MotionTdmp, ReproducesShippedDemoOnItsOwnGrid) {
  for (const char* name : {"thinning_approach.csv", "throw.csv"}) {
    const TdmpPlanner planner(load_typical_trajectory(kDataDir + "/" + name));
    const TypicalTrajectory& demo = planner.typical();
    PlanRequest r;
    r.start_m = demo.start();
    r.goal_m = demo.goal();
    r.tau_s = demo.duration_s();
    r.dt_s = demo.duration_s() / static_cast<double>(demo.size() - 1);
    const auto res = planner.plan(r);
    ASSERT_TRUE(res.ok()) << res.refusal().reason();
    ASSERT_EQ(res->trajectory.waypoints.size(), demo.size());
    double sq = 0.0;
    for (std::size_t k = 0; k < demo.size(); ++k)
      sq += (res->trajectory.waypoints[k].position_m - demo.position_m[k]).squaredNorm();
    const double rmse = std::sqrt(sq / static_cast<double>(demo.size()));
    EXPECT_LT(rmse, 1e-5) << name;
    EXPECT_LT((res->trajectory.waypoints.back().position_m - demo.goal()).norm(), 1e-5) << name;
  }
}

TEST(MotionTdmp, InvariantToTranslatingScalingAndRotatingStartAndGoal) {
  const TdmpPlanner planner(load_typical_trajectory(kDataDir + "/thinning_approach.csv"));
  PlanRequest a;
  a.start_m = Eigen::Vector3d(0.5, 0.1, 0.9);
  a.goal_m = Eigen::Vector3d(1.0, 0.3, 1.5);
  a.tau_s = 2.5;
  a.dt_s = 0.01;
  PlanRequest b = a;
  b.start_m = a.start_m + Eigen::Vector3d(-0.2, 0.3, 0.1);
  b.goal_m = b.start_m +
             0.6 * (Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitZ()) * (a.goal_m - a.start_m));
  const auto ra = planner.plan(a);
  const auto rb = planner.plan(b);
  ASSERT_TRUE(ra.ok() && rb.ok());
  const Similarity sim = similarity_for(a.start_m, a.goal_m, b.start_m, b.goal_m);
  for (std::size_t k = 0; k < ra->trajectory.waypoints.size(); ++k) {
    ASSERT_LT(
        (sim.apply(ra->trajectory.waypoints[k].position_m) - rb->trajectory.waypoints[k].position_m)
            .norm(),
        1e-9);
  }
  EXPECT_LT((rb->trajectory.waypoints.back().position_m - b.goal_m).norm(), 1e-4);
}

TEST(MotionTdmp, GoalEqualsStartIsFinite) {
  const TdmpPlanner planner(load_typical_trajectory(kDataDir + "/thinning_approach.csv"));
  PlanRequest r;
  r.start_m = r.goal_m = Eigen::Vector3d(0.8, 0.0, 1.2);
  r.tau_s = 2.0;
  r.dt_s = 0.01;
  const auto res = planner.plan(r);
  ASSERT_TRUE(res.ok()) << res.refusal().reason();
  for (const Waypoint& w : res->trajectory.waypoints)
    ASSERT_LT((w.position_m - r.goal_m).norm(), 1e-6);
}

TEST(MotionTdmp, RefusesBadRequests) {
  const TdmpPlanner planner(load_typical_trajectory(kDataDir + "/throw.csv"));
  PlanRequest r;
  r.goal_m = Eigen::Vector3d(1, 0, 0);
  r.tau_s = 0.0;
  EXPECT_FALSE(planner.plan(r).ok());
  r.tau_s = 1.0;
  r.dt_s = 2.0;
  EXPECT_FALSE(planner.plan(r).ok());
  r.dt_s = 0.01;
  r.goal_m.x() = std::nan("");
  const auto res = planner.plan(r);
  ASSERT_FALSE(res.ok());
  EXPECT_THAT(res.refusal().reason(), testing::HasSubstr("finite"));
}

TEST(MotionTdmp, ReplanKeepsPositionAndVelocityContinuousAndReachesNewGoal) {
  const TdmpPlanner planner(load_typical_trajectory(kDataDir + "/thinning_approach.csv"));
  PlanRequest r;
  r.start_m = planner.typical().start();
  r.goal_m = planner.typical().goal();
  r.tau_s = 2.0;
  r.dt_s = 0.004;
  const auto first = planner.plan(r);
  ASSERT_TRUE(first.ok());
  const Waypoint now = first->trajectory.sample(0.8);  // mid-motion, moving fast
  ASSERT_GT(now.velocity_mps.norm(), 0.1);
  const Eigen::Vector3d new_goal = r.goal_m + Eigen::Vector3d(-0.05, 0.08, 0.04);
  const auto second = planner.replan(now.position_m, now.velocity_mps, new_goal, 1.5, r.dt_s);
  ASSERT_TRUE(second.ok()) << second.refusal().reason();
  const auto& w = second->trajectory.waypoints;
  EXPECT_LT((w[0].position_m - now.position_m).norm(), 1e-12);
  EXPECT_LT((w[0].velocity_mps - now.velocity_mps).norm(), 1e-12);
  // First period after the switch: no jump beyond what the old velocity explains.
  EXPECT_LT((w[1].position_m - now.position_m - r.dt_s * now.velocity_mps).norm(), 2e-3);
  EXPECT_LT((w[1].velocity_mps - now.velocity_mps).norm(), 0.25);
  double max_dv = 0.0;
  for (std::size_t k = 1; k < w.size(); ++k)
    max_dv = std::max(max_dv, (w[k].velocity_mps - w[k - 1].velocity_mps).norm());
  EXPECT_LT(max_dv, 0.25);
  const auto longer = [&] {
    PlanRequest q;
    q.start_m = now.position_m;
    q.start_velocity_mps = now.velocity_mps;
    q.goal_m = new_goal;
    q.tau_s = 1.5;
    q.dt_s = r.dt_s;
    q.settle_s = 1.0;
    return planner.plan(q);
  }();
  ASSERT_TRUE(longer.ok());
  EXPECT_LT((longer->trajectory.waypoints.back().position_m - new_goal).norm(), 1e-4);
  EXPECT_LT((w.back().position_m - new_goal).norm(), 5e-3);
}

TEST(MotionSafety, KeepOutRefusesPathThroughRachis) {
  const TdmpPlanner planner(load_typical_trajectory(kDataDir + "/thinning_approach.csv"));
  PlanRequest r;
  r.start_m = planner.typical().start();
  r.goal_m = planner.typical().goal();
  r.tau_s = 2.0;
  r.dt_s = 0.01;
  const auto res = planner.plan(r);
  ASSERT_TRUE(res.ok());
  KeepOut ko;
  ko.volumes.push_back(
      {Eigen::Vector3d(2.0, 0.0, 2.0), Eigen::Vector3d(2.0, 0.0, 3.0), 0.05, "rachis"});
  EXPECT_FALSE(ko.first_violation(res->trajectory).has_value());
  // A capsule across the middle of the path.
  const Eigen::Vector3d mid = res->trajectory.sample(1.0).position_m;
  ko.volumes.push_back(
      {mid - Eigen::Vector3d(0, 0.3, 0), mid + Eigen::Vector3d(0, 0.3, 0), 0.04, "bunch"});
  const auto v = ko.first_violation(res->trajectory);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->volume, "bunch");
  EXPECT_THAT(v->reason(), testing::HasSubstr("bunch"));
  // The cut point itself sits at the bunch: exempt within goal_clearance_m.
  KeepOut at_goal;
  at_goal.volumes.push_back({r.goal_m, r.goal_m, 0.03, "cut"});
  EXPECT_FALSE(at_goal.first_violation(res->trajectory).has_value());
}

TEST(MotionSafety, WorkspaceRefusesFarGoal) {
  const Workspace ws;
  EXPECT_EQ(ws.check(Eigen::Vector3d(0.9, 0.0, 1.2)), "");
  EXPECT_THAT(ws.check(Eigen::Vector3d(3.0, 0.0, 1.2)), testing::HasSubstr("beyond the reach"));
  EXPECT_THAT(ws.check(Eigen::Vector3d(0.2, 0.0, 0.5)), testing::HasSubstr("inner"));
  EXPECT_THAT(ws.check(Eigen::Vector3d(0.9, 0.0, 0.0)), testing::HasSubstr("height"));
}

TEST(MotionSafety, ReplanThrottle) {
  ReplanThrottle th(0.01, 0.2);
  const Eigen::Vector3d g(1, 0, 1);
  EXPECT_TRUE(th.should_replan(0.0, g));
  th.planned(0.0, g);
  EXPECT_FALSE(th.should_replan(0.5, g + Eigen::Vector3d(0.005, 0, 0)));  // moved too little
  EXPECT_FALSE(th.should_replan(0.1, g + Eigen::Vector3d(0.05, 0, 0)));   // too soon
  EXPECT_TRUE(th.should_replan(0.25, g + Eigen::Vector3d(0.05, 0, 0)));
}

TEST(MotionOfflinePlan, PlanAndCheckRefusesWithReasons) {
  const TdmpPlanner planner(load_typical_trajectory(kDataDir + "/thinning_approach.csv"));
  PlanRequest r;
  r.start_m = planner.typical().start();
  r.goal_m = planner.typical().goal();
  r.tau_s = 2.0;
  r.dt_s = 0.01;
  EXPECT_TRUE(plan_and_check(planner, r, Workspace{}, KeepOut{}).ok());
  KeepOut ko;
  const Eigen::Vector3d mid = planner.typical().position_m[500];
  ko.volumes.push_back({mid, mid + Eigen::Vector3d(0, 0, 0.1), 0.05, "rachis"});
  const auto refused = plan_and_check(planner, r, Workspace{}, ko);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.refusal().reason(), testing::HasSubstr("rachis"));
  Workspace small;
  small.max_radius_m = 0.9;
  const auto out = plan_and_check(planner, r, small, std::nullopt);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.refusal().reason(), testing::HasSubstr("goal outside the workspace"));
}

TEST(MotionTrajectory, ThrowReleasesAtPeakSpeedMidMotion) {
  const TdmpPlanner planner(load_typical_trajectory(kDataDir + "/throw.csv"));
  PlanRequest r;
  r.start_m = planner.typical().start();
  r.goal_m = planner.typical().goal();
  r.tau_s = 5.0;
  r.dt_s = 0.01;
  const auto res = planner.plan(r);
  ASSERT_TRUE(res.ok());
  const std::size_t i = peak_speed_index(res->trajectory);
  const double t = res->trajectory.waypoints[i].time_s;
  EXPECT_GT(t, 1.0);
  EXPECT_LT(t, 4.0);
  for (const Waypoint& w : res->trajectory.waypoints)
    EXPECT_LE(w.velocity_mps.norm(), res->trajectory.waypoints[i].velocity_mps.norm());
}

TEST(MotionOfflinePlan, WritesCsvAndReportsProblems) {
  OfflinePlanRequest req;
  req.typical_path = kDataDir + "/thinning_approach.csv";
  req.start_m = parse_vector3("0.5,0,1.0");
  req.goal_m = parse_vector3("0.9,0.1,1.5");
  req.tau_s = 2.0;
  req.dt_s = 0.01;
  req.out_path = temp_path("traj.csv");
  req.workspace = Workspace{};
  const auto res = plan_offline(req);
  ASSERT_TRUE(res.ok()) << res.refusal().reason();
  std::ifstream in(req.out_path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,z,vx,vy,vz");
  std::size_t lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, res->trajectory.waypoints.size());
  std::filesystem::remove(req.out_path);

  req.goal_m = Eigen::Vector3d(4, 0, 1);
  EXPECT_THAT(plan_offline(req).refusal().reason(), testing::HasSubstr("workspace"));
  req.goal_m = Eigen::Vector3d(0.9, 0.1, 1.5);
  req.typical_path = "/nonexistent.csv";
  EXPECT_THAT(plan_offline(req).refusal().reason(), testing::HasSubstr("/nonexistent.csv"));
  EXPECT_THROW(parse_vector3("1,2"), std::invalid_argument);
  EXPECT_THROW(parse_vector3("1,2,x"), std::invalid_argument);
}

}  // namespace
}  // namespace datethin::motion
