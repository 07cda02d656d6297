// tdmp-planner and arm-sim against real topics: MetaParameters -> Trajectory -> TaskOutcome with
// two tasks queued on one arm, a planner rejection, SafetyStop hold and resume, clean SIGINT exit,
// and the planner's offline `plan` subcommand. arm-sim runs at 10x and owns the clock.
#include "datethin/dds/sample.hpp"
#include "datethin/dds/waitset.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "task_samples.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {
// Both services in one leased domain, with the probes the tests talk through.
class MotionServices : public ::testing::Test {
 protected:
  void SetUp() override {
    participant_ = std::make_unique<dds::Participant>(domain_.id());
    meta_ = std::make_unique<Probe<datethin_MetaParameters>>(*participant_);
    trajectories_ = std::make_unique<Probe<datethin_Trajectory>>(*participant_);
    outcomes_ = std::make_unique<Probe<datethin_TaskOutcome>>(*participant_);
    safety_ = std::make_unique<dds::Writer<datethin_SafetyStop>>(*participant_);
    arm_states_ = std::make_unique<dds::Reader<datethin_ArmState>>(*participant_);
    planner_ = std::make_unique<Process>(bin_path("tdmp-planner"), std::vector<std::string>{},
                                         domain_.id());
    arm_ = std::make_unique<Process>(bin_path("arm-sim"),
                                     std::vector<std::string>{"--rate-factor", "10"}, domain_.id());
    ASSERT_TRUE(meta_->writer().wait_for_matched(1, 20s)) << planner_->stderr_text();
    ASSERT_TRUE(trajectories_->reader().wait_for_matched(1, 20s)) << planner_->stderr_text();
    ASSERT_TRUE(outcomes_->reader().wait_for_matched(2, 20s)) << arm_->stderr_text();
    ASSERT_TRUE(safety_->wait_for_matched(1, 20s)) << arm_->stderr_text();
    ASSERT_TRUE(arm_states_->wait_for_matched(1, 20s)) << arm_->stderr_text();
    // The arm is up and stepping when its first ArmState arrives.
    ASSERT_TRUE(wait_arm([](const datethin_ArmState&) { return true; }, 20s))
        << arm_->stderr_text();
  }

  void TearDown() override {
    // Both stop on SIGINT with exit code 0.
    for (auto* p : {arm_.get(), planner_.get()}) {
      if (p == nullptr) continue;
      const ExitStatus st = p->stop();
      EXPECT_TRUE(st.exited) << p->stderr_text();
      EXPECT_EQ(st.code, 0) << p->stderr_text();
    }
  }

  // Takes ArmState samples until `done` holds for one (returned) or the deadline passes.
  std::optional<datethin_ArmState> wait_arm(
      const std::function<bool(const datethin_ArmState&)>& done,
      std::chrono::milliseconds timeout) {
    dds::WaitSet ws(participant_->handle());
    dds::ReadCondition rc(arm_states_->handle());
    ws.attach(rc.handle(), 1);
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      for (const auto& s : arm_states_->take()) {
        if (s.valid() && done(*s.data)) return *s.data;
      }
      const auto left = until - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return std::nullopt;
      (void)ws.wait(std::chrono::duration_cast<std::chrono::nanoseconds>(left));
    }
  }

  void send(datethin_MetaParameters m) { meta_->writer().write(m); }
  void safety(datethin_SafetyCommand command) {
    datethin_SafetyStop s{};
    dds::set_string(s.source, "motion-test");
    s.command = command;
    dds::set_string(s.reason, "test");
    safety_->write(s);
  }
  std::vector<dds::Owned<datethin_TaskOutcome>> outcomes_for(std::size_t n,
                                                             std::chrono::milliseconds timeout) {
    return outcomes_->collect_n(n, timeout);
  }

  DomainLease domain_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<Probe<datethin_MetaParameters>> meta_;
  std::unique_ptr<Probe<datethin_Trajectory>> trajectories_;
  std::unique_ptr<Probe<datethin_TaskOutcome>> outcomes_;
  std::unique_ptr<dds::Writer<datethin_SafetyStop>> safety_;
  std::unique_ptr<dds::Reader<datethin_ArmState>> arm_states_;
  std::unique_ptr<Process> planner_;
  std::unique_ptr<Process> arm_;
};
}  // namespace

TEST_F(MotionServices, TwoTasksQueuedOnOneArmEndDoneInOrder) {
  send(thinning_meta(1, kGoalA));
  send(thinning_meta(2, kGoalB));

  const auto trajectories = trajectories_->collect_n(2, 20s);
  ASSERT_EQ(trajectories.size(), 2u) << planner_->stderr_text() << arm_->stderr_text();
  for (const auto& t : trajectories) {
    EXPECT_EQ(t->revision, 1u);
    EXPECT_FALSE(t->replanned);
    EXPECT_GT(t->start_time_ns, 0);
    ASSERT_GT(t->waypoints._length, 10u);
    EXPECT_GT(t->dmp.weights._length, 0u);
    EXPECT_EQ(dds::get_string(t->dmp.formulation), "hoffmann2009");
    // The thinning motion (docs/tdmp-planner.md): the cut waypoint, the last of the dwell, sits on
    // the goal; the trajectory ends at rest on the retreat point, cut_offset_m (0.12 m) from it.
    std::size_t cut = 0;
    for (std::size_t i = 0; i < t->waypoints._length; ++i) {
      if (distance(t->waypoints._buffer[i].position_m, t->goal_m) <=
          distance(t->waypoints._buffer[cut].position_m, t->goal_m)) {
        cut = i;
      }
    }
    EXPECT_LT(distance(t->waypoints._buffer[cut].position_m, t->goal_m), 1e-9);
    EXPECT_LT(cut + 10, t->waypoints._length);
    const auto& last = t->waypoints._buffer[t->waypoints._length - 1];
    EXPECT_NEAR(distance(last.position_m, t->goal_m), 0.12, 1e-9);
    EXPECT_EQ(distance(last.velocity_m_s, {0.0, 0.0, 0.0}), 0.0);
    const auto& q = last.tool_orientation;
    EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 1e-9);
  }
  EXPECT_EQ(trajectories[0]->task_id, 1u);
  EXPECT_EQ(trajectories[1]->task_id, 2u);
  // Task 2 is planned from where task 1 ends (its retreat point): the arm runs them one after the
  // other.
  const auto& first = *trajectories[0];
  EXPECT_LT(distance(trajectories[1]->waypoints._buffer[0].position_m,
                     first.waypoints._buffer[first.waypoints._length - 1].position_m),
            1e-9);

  const auto outcomes = outcomes_for(2, 30s);
  ASSERT_EQ(outcomes.size(), 2u) << arm_->stderr_text();
  EXPECT_EQ(outcomes[0]->task_id, 1u);
  EXPECT_EQ(outcomes[1]->task_id, 2u);
  for (const auto& o : outcomes) {
    EXPECT_EQ(o->status, datethin_STATUS_DONE) << dds::get_string(o->reason);
    EXPECT_EQ(o->stage, datethin_STAGE_ARM);
    EXPECT_EQ(dds::get_string(o->arm_id), "arm-sim");
    EXPECT_LT(o->movement_error_m, 0.005);
    EXPECT_LT(distance(o->cut_position_m, o->goal_m),
              0.005);  // the tool at the cut, not at the retreat point
    EXPECT_LT(o->tracking_error_max_m, 0.05);
    EXPECT_GT(o->duration_s, 1.0);
    EXPECT_EQ(o->fruits_left, -1);  // no BunchTruth: movement error only
  }
  // Queued, not parallel: task 2's motion took place after task 1 ended (simulated time).
  const double between_s =
      static_cast<double>(outcomes[1]->header.source_time_ns - outcomes[0]->header.source_time_ns) *
      1e-9;
  EXPECT_GE(between_s, 0.9 * outcomes[1]->duration_s) << arm_->stderr_text();
}

TEST_F(MotionServices, GoalOutsideTheWorkspaceIsRejectedByThePlanner) {
  send(thinning_meta(5, {3.0, 0.0, 1.0}));
  const auto outcomes = outcomes_for(1, 20s);
  ASSERT_EQ(outcomes.size(), 1u) << planner_->stderr_text();
  EXPECT_EQ(outcomes[0]->task_id, 5u);
  EXPECT_EQ(outcomes[0]->status, datethin_STATUS_REJECTED);
  EXPECT_EQ(outcomes[0]->stage, datethin_STAGE_PLANNER);
  EXPECT_THAT(std::string(dds::get_string(outcomes[0]->reason)), testing::HasSubstr("workspace"))
      << dds::get_string(outcomes[0]->reason);
}

TEST_F(MotionServices, SafetyHoldStopsTheToolAndResumeContinues) {
  send(thinning_meta(7, kGoalA, 10.0));  // 10 s of simulated motion: 1 s of wall time at 10x
  ASSERT_TRUE(wait_arm(
      [](const auto& s) { return s.mode == datethin_ARM_MOVING && s.active_task_id == 7; }, 20s))
      << arm_->stderr_text();
  safety(datethin_SAFETY_HOLD);
  const auto held = wait_arm([](const auto& s) { return s.mode == datethin_ARM_HOLDING; }, 10s);
  ASSERT_TRUE(held.has_value()) << arm_->stderr_text();
  EXPECT_EQ(held->active_task_id, 7u);
  // Fifty more control periods: the tool stays put.
  int samples = 0;
  double moved_m = 0.0;
  (void)wait_arm(
      [&](const auto& s) {
        EXPECT_EQ(s.mode, datethin_ARM_HOLDING);
        moved_m = std::max(moved_m, distance(s.tool_pose.position_m, held->tool_pose.position_m));
        return ++samples >= 50;
      },
      10s);
  EXPECT_GE(samples, 50);
  EXPECT_LT(moved_m, 1e-9);

  safety(datethin_SAFETY_RESUME);
  ASSERT_TRUE(wait_arm([](const auto& s) { return s.mode == datethin_ARM_MOVING; }, 10s));
  const auto outcomes = outcomes_for(1, 30s);
  ASSERT_EQ(outcomes.size(), 1u) << arm_->stderr_text();
  EXPECT_EQ(outcomes[0]->task_id, 7u);
  EXPECT_EQ(outcomes[0]->status, datethin_STATUS_DONE) << dds::get_string(outcomes[0]->reason);
  EXPECT_LT(outcomes[0]->movement_error_m, 0.005);
}

TEST(MotionServicesOffline, PlanWritesTheTrajectoryAndRefusesBadArguments) {
  DomainLease domain;
  const datethin::test_support::TempDir dir("datethin-motion-plan");
  const std::string out = (dir / "plan.csv").string();
  const std::string typical =
      (std::filesystem::path(DATETHIN_MOTION_DATA_DIR) / "thinning_approach.csv").string();
  std::string err;
  const ExitStatus ok =
      run_to_end(bin_path("tdmp-planner"),
                 {"plan", "--typical", typical, "--start", "0.785,0,1.08", "--goal",
                  "0.85,0.12,1.35", "--tau", "2", "--dt", "0.01", "--out", out},
                 domain.id(), 30s, nullptr, &err);
  EXPECT_TRUE(ok.exited);
  EXPECT_EQ(ok.code, 0) << err;
  std::ifstream in(out);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,z,vx,vy,vz");
  std::size_t rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 201u);

  const ExitStatus bad = run_to_end(bin_path("tdmp-planner"),
                                    {"plan", "--typical", typical, "--start", "0.785,zero,1.08",
                                     "--goal", "0.85,0.12,1.35", "--tau", "2", "--out", out},
                                    domain.id(), 30s, nullptr, &err);
  EXPECT_TRUE(bad.exited);
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(err, testing::HasSubstr("not a number"));
}

TEST_F(MotionServices, NewerRevisionOfTheRunningTaskIsReplannedFromTheArm) {
  send(thinning_meta(9, kGoalA, 10.0));
  const auto original = trajectories_->collect_n(1, 20s);
  ASSERT_EQ(original.size(), 1u) << planner_->stderr_text();
  EXPECT_FALSE(original[0]->replanned);
  const datethin_Vector3 start = original[0]->waypoints._buffer[0].position_m;
  // Well under way: the tool is 5 cm from where the task started.
  const auto moving = wait_arm(
      [&](const auto& s) {
        return s.mode == datethin_ARM_MOVING && s.active_task_id == 9 &&
               distance(s.tool_pose.position_m, start) > 0.05;
      },
      20s);
  ASSERT_TRUE(moving.has_value()) << arm_->stderr_text();
  // The bunch moved 3 cm: revision 2 continues from wherever the tool is now.
  const datethin_Vector3 moved{kGoalA.x, kGoalA.y - 0.03, kGoalA.z};
  auto revised = thinning_meta(9, moved, 10.0);
  revised.revision = 2;
  send(revised);
  const auto replanned = trajectories_->collect_n(1, 20s);
  ASSERT_EQ(replanned.size(), 1u) << planner_->stderr_text();
  EXPECT_EQ(replanned[0]->revision, 2u);
  EXPECT_TRUE(replanned[0]->replanned);
  // It starts near where the tool was then (not at the original start) and ends on the new goal.
  // The planner's latest ArmState may be a period or two older than the one this test saw.
  const auto& first = replanned[0]->waypoints._buffer[0];
  EXPECT_GT(distance(first.position_m, start), 0.025);
  EXPECT_LT(distance(first.position_m, moving->tool_pose.position_m), 0.05);
  EXPECT_LT(distance(replanned[0]->goal_m, moved), 1e-9);

  const auto outcomes = outcomes_for(1, 30s);
  ASSERT_EQ(outcomes.size(), 1u) << arm_->stderr_text();
  EXPECT_EQ(outcomes[0]->status, datethin_STATUS_DONE) << dds::get_string(outcomes[0]->reason);
  EXPECT_EQ(outcomes[0]->revision, 2u);
  EXPECT_LT(distance(outcomes[0]->goal_m, moved), 1e-9);
  EXPECT_LT(outcomes[0]->movement_error_m, 0.005);
}

TEST_F(MotionServices, CancelEndsTheQueuedAndTheRunningTask) {
  dds::Writer<datethin_TaskCancel> cancel(*participant_);
  ASSERT_TRUE(cancel.wait_for_matched(2, 20s));  // planner and arm
  send(thinning_meta(11, kGoalA, 10.0));
  send(thinning_meta(12, kGoalB, 10.0));
  ASSERT_TRUE(
      wait_arm([](const auto& s) { return s.active_task_id == 11 && s.queue_length == 1; }, 20s))
      << arm_->stderr_text();
  for (const std::uint64_t id : {12u, 11u}) {
    datethin_TaskCancel c{};
    c.task_id = id;
    dds::set_string(c.reason, "operator");
    cancel.write(c);
  }
  const auto outcomes = outcomes_for(2, 20s);
  ASSERT_EQ(outcomes.size(), 2u) << arm_->stderr_text();
  for (const auto& o : outcomes) {
    EXPECT_EQ(o->status, datethin_STATUS_CANCELLED);
    EXPECT_EQ(o->stage, datethin_STAGE_ARM);
    EXPECT_THAT(std::string(dds::get_string(o->reason)), testing::HasSubstr("operator"));
  }
  EXPECT_TRUE(wait_arm(
      [](const auto& s) { return s.mode == datethin_ARM_IDLE && s.queue_length == 0; }, 10s));
}

TEST_F(MotionServices, EmergencyStopCancelsEveryTaskAndLatches) {
  send(thinning_meta(13, kGoalA, 10.0));
  send(thinning_meta(14, kGoalB, 10.0));
  ASSERT_TRUE(
      wait_arm([](const auto& s) { return s.active_task_id == 13 && s.queue_length == 1; }, 20s))
      << arm_->stderr_text();
  safety(datethin_SAFETY_EMERGENCY_STOP);
  const auto outcomes = outcomes_for(2, 20s);
  ASSERT_EQ(outcomes.size(), 2u) << arm_->stderr_text();
  for (const auto& o : outcomes) {
    EXPECT_EQ(o->status, datethin_STATUS_CANCELLED);
    EXPECT_THAT(std::string(dds::get_string(o->reason)), testing::HasSubstr("emergency stop"));
  }
  EXPECT_TRUE(
      wait_arm([](const auto& s) { return s.mode == datethin_ARM_EMERGENCY_STOPPED; }, 10s));
  safety(datethin_SAFETY_RESUME);
  EXPECT_TRUE(wait_arm([](const auto& s) { return s.mode == datethin_ARM_IDLE; }, 10s));
}

TEST_F(MotionServices, ArmHoldsByItselfWhenItsTrajectorySourceGoesSilent) {
  dds::Reader<datethin_ServiceStatus> status(*participant_);
  send(thinning_meta(15, kGoalA, 10.0));
  ASSERT_TRUE(wait_arm(
      [](const auto& s) { return s.mode == datethin_ARM_MOVING && s.active_task_id == 15; }, 20s))
      << arm_->stderr_text();
  // No Trajectory writer left: the probe's and then the planner's go away.
  trajectories_.reset();
  const ExitStatus st = planner_->stop();
  EXPECT_TRUE(st.exited);
  EXPECT_EQ(st.code, 0) << planner_->stderr_text();
  const auto held = wait_arm([](const auto& s) { return s.mode == datethin_ARM_HOLDING; }, 10s);
  ASSERT_TRUE(held.has_value()) << arm_->stderr_text();
  EXPECT_EQ(held->active_task_id, 15u);

  // ServiceStatus says why.
  dds::WaitSet ws(participant_->handle());
  dds::ReadCondition rc(status.handle());
  ws.attach(rc.handle(), 1);
  bool degraded = false;
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (!degraded && std::chrono::steady_clock::now() < until) {
    for (const auto& s : status.take()) {
      if (s.valid() && dds::get_string(s.data->service) == "arm-sim" &&
          s.data->state == datethin_SERVICE_DEGRADED &&
          std::string(dds::get_string(s.data->last_error)).find("silent") != std::string::npos) {
        degraded = true;
      }
    }
    if (!degraded) (void)ws.wait(std::chrono::milliseconds(200));
  }
  EXPECT_TRUE(degraded);
}

TEST_F(MotionServices, ThrowEndsDoneWithReleaseAtPeakSpeedAndABallisticLanding) {
  datethin_MetaParameters m{};
  m.task_id = 21;
  m.revision = 1;
  m.kind = datethin_TASK_THROWING;
  // From the home pose the throw swings out and up to R = 0.95 m, beta = 18 deg, h = 0.6 m.
  m.throw_angle_deg = 18.0;
  m.throw_height_m = 0.6;
  m.throw_radius_m = 0.95;
  m.duration_s = 5.0;
  m.flight_model = datethin_FLIGHT_BALLISTIC;
  send(m);
  const auto outcomes = outcomes_for(1, 30s);
  ASSERT_EQ(outcomes.size(), 1u) << arm_->stderr_text();
  const auto& o = outcomes[0];
  EXPECT_EQ(o->kind, datethin_TASK_THROWING);
  EXPECT_EQ(o->status, datethin_STATUS_DONE)
      << dds::get_string(o->reason) << planner_->stderr_text();
  EXPECT_LT(o->movement_error_m, 0.005);
  const double beta = 18.0 * std::numbers::pi / 180.0;
  EXPECT_LT(distance(o->goal_m, {0.95 * std::cos(beta), 0.95 * std::sin(beta), 0.6}), 1e-9);
  const auto& v = o->release_velocity_m_s;
  EXPECT_GT(std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z), 0.05);
  EXPECT_GT(o->landing_radius_m, 0.0);
}

TEST_F(MotionServices, ThinningIsScoredAgainstTheBunchTruth) {
  dds::Writer<datethin_BunchTruth> truth_writer(*participant_);
  ASSERT_TRUE(truth_writer.wait_for_matched(1, 20s));  // the arm
  auto m = thinning_meta(31, kGoalA);
  m.bunch_id = 31;
  // One bottom-cluster spikelet with a fruitlet on each side of the cut, one inner-cluster one.
  const datethin_Vector3 b = m.bundling_point_m;
  std::vector<datethin_Fruitlet> kept{{{b.x, b.y, b.z - 0.05}, 0.01},
                                      {{b.x, b.y, b.z - 0.25}, 0.01}};
  std::vector<datethin_Fruitlet> inner{{{b.x, b.y, b.z - 0.02}, 0.01}};
  std::vector<datethin_Spikelet> spikelets(2);
  spikelets[0].cluster = 0;
  dds::borrow(spikelets[0].fruitlets, kept.data(), kept.size());
  spikelets[1].cluster = 1;
  dds::borrow(spikelets[1].fruitlets, inner.data(), inner.size());
  datethin_BunchTruth truth{};
  truth.bunch_id = 31;
  truth.remaining_length_cm = 14.0;
  truth.target_fruits_left = 1;
  truth.bundling_point_m = b;
  truth.bunch_pose.orientation = {1.0, 0.0, 0.0, 0.0};
  dds::borrow(truth.spikelets, spikelets.data(), spikelets.size());
  truth_writer.write(truth);
  ASSERT_EQ(dds_wait_for_acks(truth_writer.handle(), DDS_SECS(5)), DDS_RETCODE_OK);

  send(m);
  const auto outcomes = outcomes_for(1, 30s);
  ASSERT_EQ(outcomes.size(), 1u) << arm_->stderr_text();
  const auto& o = outcomes[0];
  EXPECT_EQ(o->status, datethin_STATUS_DONE) << dds::get_string(o->reason);
  EXPECT_DOUBLE_EQ(o->true_remaining_length_cm, 14.0);
  EXPECT_NEAR(o->achieved_remaining_length_cm, kRemainingLengthCm, 0.5);
  EXPECT_DOUBLE_EQ(o->planned_remaining_length_cm, kRemainingLengthCm);
  EXPECT_EQ(o->fruits_left, 1);
  EXPECT_EQ(o->fruits_target, 1);
  EXPECT_LT(distance(o->cut_position_m, kGoalA), 0.005);
}

TEST_F(MotionServices, PathThroughTheRachisIsRejectedByThePlanner) {
  // A bunch hanging along the line from the home tool position (0.785, 0, 1.08) to goal A: its
  // rachis runs back through the start of the approach.
  const datethin_Vector3 home{0.785, 0.0, 1.08};
  const double dx = kGoalA.x - home.x, dy = kGoalA.y - home.y, dz = kGoalA.z - home.z;
  const double n = std::sqrt(dx * dx + dy * dy + dz * dz);
  auto m = thinning_meta(17, kGoalA);
  m.remaining_length_cm = 20.0;
  m.cut_direction = {dx / n, dy / n, dz / n};
  m.bundling_point_m = {kGoalA.x - 0.2 * dx / n, kGoalA.y - 0.2 * dy / n, kGoalA.z - 0.2 * dz / n};
  send(m);
  const auto outcomes = outcomes_for(1, 20s);
  ASSERT_EQ(outcomes.size(), 1u) << planner_->stderr_text();
  EXPECT_EQ(outcomes[0]->status, datethin_STATUS_REJECTED);
  EXPECT_EQ(outcomes[0]->stage, datethin_STAGE_PLANNER);
  const std::string reason(dds::get_string(outcomes[0]->reason));
  EXPECT_THAT(reason, testing::HasSubstr("keep-out volume 'rachis'"));
}
