// The throwing task over DDS (issue 7 item 6): ThrowRequest -> meta-mapper (a throwing model
// trained here) -> tdmp-planner -> arm-sim -> TaskOutcome with the landing point, checked against
// the offline path (robot::ThrowSimulator) for the same meta parameters, arm state and flight
// model.
#include "datethin/dds/sample.hpp"
#include "datethin/dds/waitset.hpp"
#include "datethin/robot/throw_sim.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

Eigen::Vector3d vec(const datethin_Vector3& v) {
  return {v.x, v.y, v.z};
}

robot::ThrowSimulator simulator() {
  return robot::ThrowSimulator(motion::TdmpPlanner(
      motion::load_typical_trajectory(std::string(DATETHIN_MOTION_DATA_DIR) + "/throw.csv")));
}

// Training throws from the thesis's domain through the offline path (ballistic flight).
void write_throws(const fs::path& file, const robot::ThrowSimulator& sim, int n) {
  std::mt19937_64 rng(5);
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::ofstream csv(file);
  csv << "r,alpha,beta,h,R\n" << std::setprecision(10);
  for (int i = 0; i < n; ++i) {
    const double beta = -45.0 + 90.0 * uniform(), h = 0.04 + 0.10 * uniform(),
                 R = 0.5 + 0.2 * uniform();
    const robot::ThrowOutcome o = sim.simulate({beta, h, R, 5.0}, robot::FlightModel::ballistic);
    ASSERT_TRUE(o.ok) << o.reason;
    csv << o.landing.radius_m << "," << o.landing.angle_deg << "," << beta << "," << h << "," << R
        << "\n";
  }
}

// A minimum-jerk straight line from `a` to `b` over `duration_s`: brings the arm from home to the
// thesis's throwing start (a throw planned from home would pass too close to the shoulder).
datethin_Trajectory move(std::uint64_t task_id, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         double duration_s, std::vector<datethin_Waypoint>& storage) {
  const double dt = 0.01;
  const auto n = static_cast<std::size_t>(std::lround(duration_s / dt)) + 1;
  storage.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double u = static_cast<double>(k) / static_cast<double>(n - 1);
    const double s = 10 * std::pow(u, 3) - 15 * std::pow(u, 4) + 6 * std::pow(u, 5);
    const Eigen::Vector3d p = a + s * (b - a);
    storage[k] = datethin_Waypoint{
        static_cast<double>(k) * dt, {p.x(), p.y(), p.z()}, {0, 0, 0}, {0, 0, 0}, {1, 0, 0, 0}};
  }
  datethin_Trajectory t{};
  t.task_id = task_id;
  t.revision = 1;
  t.kind = datethin_TASK_THINNING;
  t.dt_s = dt;
  t.goal_m = {b.x(), b.y(), b.z()};
  dds::set_string(t.dmp.formulation, "hoffmann2009");
  t.dmp.tau_s = duration_s;
  t.dmp.start_m = {a.x(), a.y(), a.z()};
  t.dmp.goal_m = t.goal_m;
  dds::borrow(t.waypoints, storage.data(), storage.size());
  return t;
}

// The first sample of `task_id` on a probe's topic (nullopt after `timeout`). A shallow copy: its
// sequences point into freed samples, only its plain fields may be read.
template <typename T>
std::optional<T> first_of(Probe<T>& probe, std::uint64_t task_id,
                          std::chrono::milliseconds timeout) {
  const auto got = probe.collect(
      [&](const auto& all) {
        return std::any_of(all.begin(), all.end(),
                           [&](const auto& s) { return s->task_id == task_id; });
      },
      timeout);
  for (const auto& s : got) {
    if (s->task_id == task_id) return *s;
  }
  return std::nullopt;
}

}  // namespace

TEST(ThrowingServices, RequestsLandWhereTheOfflinePathLandsThem) {
  DomainLease domain;
  datethin::test_support::TempDir temp("datethin-throwing");
  const fs::path& dir = temp.path();
  fs::create_directories(dir / "models");
  const robot::ThrowSimulator sim = simulator();
  write_throws(dir / "throws.csv", sim, 100);
  std::string err;
  const ExitStatus trained =
      run_to_end(bin_path("datethin-learn"),
                 {"train", "--data", (dir / "throws.csv").string(), "--inputs", "r,alpha",
                  "--outputs", "beta,h,R", "--method", "kernel-ridge", "--out",
                  (dir / "models" / "throwing.json").string()},
                 std::nullopt, 120s, nullptr, &err);
  ASSERT_EQ(trained.code, 0) << err;
  // The throwing experiment's workspace: the thesis's h starts at 40 mm (docs/throwing.md).
  std::ofstream(dir / "planner.json") << "{\"workspace_min_height_m\": 0.02}\n";

  const dds::Participant participant(domain.id());
  Probe<datethin_ThrowRequest> requests(participant);
  Probe<datethin_Trajectory> trajectories(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  dds::Reader<datethin_ArmState> arm_states(participant);
  Process mapper(bin_path("meta-mapper"), {"--models", (dir / "models").string()}, domain.id());
  Process planner(bin_path("tdmp-planner"), {"--config", (dir / "planner.json").string()},
                  domain.id());
  Process arm(bin_path("arm-sim"), {"--rate-factor", "10"}, domain.id());
  ASSERT_TRUE(requests.writer().wait_for_matched(1, 20s)) << mapper.stderr_text();
  ASSERT_TRUE(trajectories.reader().wait_for_matched(1, 20s)) << planner.stderr_text();
  ASSERT_TRUE(outcomes.reader().wait_for_matched(3, 20s));
  ASSERT_TRUE(arm_states.wait_for_matched(1, 20s)) << arm.stderr_text();

  // The newest ArmState of the idle arm once `task_id` has ended.
  auto idle_state = [&]() -> std::optional<datethin_ArmState> {
    dds::WaitSet ws(participant.handle());
    dds::ReadCondition rc(arm_states.handle());
    ws.attach(rc.handle(), 1);
    const auto until = std::chrono::steady_clock::now() + 20s;
    while (std::chrono::steady_clock::now() < until) {
      std::optional<datethin_ArmState> last;
      for (const auto& s : arm_states.take()) {
        if (s.valid() && s.data->mode == datethin_ARM_IDLE && s.data->active_task_id == 0 &&
            s.data->queue_length == 0) {
          last = *s.data;
        }
      }
      if (last) return last;
      (void)ws.wait(std::chrono::milliseconds(200));
    }
    return std::nullopt;
  };
  auto outcome_of = [&](std::uint64_t task_id) { return first_of(outcomes, task_id, 60s); };

  // Before every throw the arm goes back to the throwing start (the first time from home), so every
  // throw starts where the model's training throws started.
  std::vector<datethin_Waypoint> storage;
  std::uint64_t move_id = 100;
  auto to_start = [&](const Eigen::Vector3d& from) {
    trajectories.writer().write(move(++move_id, from, sim.typical_start(), 3.0, storage));
    const auto moved = outcome_of(move_id);
    ASSERT_TRUE(moved.has_value()) << arm.stderr_text();
    ASSERT_EQ(moved->status, datethin_STATUS_DONE) << dds::get_string(moved->reason);
  };
  // From home a throw is refused by the planner, and the reason says where throws start.
  {
    datethin_ThrowRequest from_home{};
    from_home.task_id = 150;
    from_home.revision = 1;
    from_home.landing_radius_m = 0.55;
    from_home.landing_angle_deg = 0.0;
    from_home.flight_model = datethin_FLIGHT_BALLISTIC;
    requests.writer().write(from_home);
    const auto refused = outcome_of(150);
    ASSERT_TRUE(refused.has_value()) << planner.stderr_text();
    EXPECT_EQ(refused->status, datethin_STATUS_REJECTED) << dds::get_string(refused->reason);
    EXPECT_EQ(refused->stage, datethin_STAGE_PLANNER);
    EXPECT_THAT(dds::get_string(refused->reason), testing::HasSubstr("from the throwing start"));
  }
  to_start(sim.kinematics().forward(robot::JointVector::Zero()).translation());

  struct Request {
    double r_m, alpha_deg;
    datethin_FlightModel model;
  };
  const std::vector<Request> batch{{0.52, -25.0, datethin_FLIGHT_BALLISTIC},
                                   {0.60, 10.0, datethin_FLIGHT_ADAPTED},
                                   {0.58, 30.0, datethin_FLIGHT_BALLISTIC},
                                   {0.55, 0.0, datethin_FLIGHT_ADAPTED}};
  std::uint64_t task_id = 200;
  for (const Request& q : batch) {
    ++task_id;
    const auto state = idle_state();
    ASSERT_TRUE(state.has_value()) << arm.stderr_text();
    robot::JointVector joints;
    for (int j = 0; j < robot::kJointCount; ++j) joints[j] = state->joint_position_rad[j];
    if (task_id > 201) {
      to_start(vec(state->tool_pose.position_m));
      const auto at_start = idle_state();
      ASSERT_TRUE(at_start.has_value());
      for (int j = 0; j < robot::kJointCount; ++j) joints[j] = at_start->joint_position_rad[j];
    }

    datethin_ThrowRequest request{};
    request.task_id = task_id;
    request.revision = 1;
    request.landing_radius_m = q.r_m;
    request.landing_angle_deg = q.alpha_deg;
    request.flight_model = q.model;
    requests.writer().write(request);

    const auto planned = first_of(trajectories, task_id, 30s);
    const datethin_Trajectory* plan = planned ? &*planned : nullptr;
    ASSERT_NE(plan, nullptr) << mapper.stderr_text() << planner.stderr_text();
    const auto outcome = outcome_of(task_id);
    ASSERT_TRUE(outcome.has_value()) << arm.stderr_text();
    ASSERT_EQ(outcome->status, datethin_STATUS_DONE) << dds::get_string(outcome->reason);
    EXPECT_EQ(outcome->stage, datethin_STAGE_ARM);

    // The offline path with the meta parameters the mapper chose, the start the planner used and
    // the arm's joints: the same release and landing.
    const robot::FlightModel model = q.model == datethin_FLIGHT_ADAPTED
                                         ? robot::FlightModel::adapted
                                         : robot::FlightModel::ballistic;
    const robot::ThrowOutcome offline = sim.simulate_from(
        {plan->throw_angle_deg, plan->throw_height_m, plan->throw_radius_m, plan->dmp.tau_s}, model,
        joints, nullptr, vec(plan->dmp.start_m));
    ASSERT_TRUE(offline.ok) << offline.reason;
    EXPECT_LT((vec(outcome->release_position_m) - offline.release.position_m).norm(), 1e-9);
    EXPECT_LT((vec(outcome->release_velocity_m_s) - offline.release.velocity_mps).norm(), 1e-7);
    EXPECT_NEAR(outcome->landing_radius_m, offline.landing.radius_m, 1e-9);
    EXPECT_NEAR(outcome->landing_angle_deg, offline.landing.angle_deg, 1e-7);
    // And the mapping put the ball near the requested point (kernel ridge on 100 throws).
    EXPECT_NEAR(outcome->landing_radius_m, q.r_m, 0.03 * q.r_m);
    EXPECT_NEAR(outcome->landing_angle_deg, q.alpha_deg, 2.0);
  }
  // Every service stops on SIGINT with exit code 0.
  for (Process* p : {&arm, &planner, &mapper}) {
    const ExitStatus st = p->stop();
    EXPECT_TRUE(st.exited) << "signal " << st.signal << ": " << p->stderr_text();
    EXPECT_EQ(st.code, 0) << p->stderr_text();
  }
  temp.keep_if_failed();
}
