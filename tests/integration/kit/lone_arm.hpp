#pragma once
// arm-sim alone in a leased domain for the arm's bad-input tests, with the good Trajectory and
// BunchTruth samples they start from.
#include "datethin/dds/sample.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "task_samples.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

namespace datethin::testkit {

// A straight, smooth thinning trajectory from the arm's home tool position to `goal` in `motion_s`
// (waypoints every 10 ms, then 0.3 s at rest on the goal), owning its waypoint storage.
struct TrajectorySample {
  std::vector<datethin_Waypoint> waypoints;
  std::vector<double> weights{0.0, 0.0, 0.0};
  datethin_Trajectory t{};

  TrajectorySample(std::uint64_t task_id, datethin_Vector3 goal, double motion_s = 1.0) {
    const datethin_Vector3 home{0.785, 0.0, 1.08};
    const double dt = 0.01;
    const int steps = static_cast<int>(std::lround(motion_s / dt));
    for (int i = 0; i <= steps + 30; ++i) {
      const double u = std::min(1.0, static_cast<double>(i) / steps);
      const double s = u * u * (3.0 - 2.0 * u);  // smoothstep: at rest at both ends
      datethin_Waypoint w{};
      w.t_s = i * dt;
      w.position_m = {home.x + s * (goal.x - home.x), home.y + s * (goal.y - home.y),
                      home.z + s * (goal.z - home.z)};
      w.tool_orientation = {1.0, 0.0, 0.0, 0.0};
      waypoints.push_back(w);
    }
    t.task_id = task_id;
    t.revision = 1;
    t.kind = datethin_TASK_THINNING;
    t.dt_s = dt;
    t.goal_m = goal;
    t.remaining_length_cm = kRemainingLengthCm;
    dds::set_string(t.dmp.formulation, "hoffmann2009");
    t.dmp.alpha_z = 25.0;
    t.dmp.beta_z = 6.25;
    t.dmp.alpha_x = 4.0;
    t.dmp.tau_s = motion_s;
    t.dmp.basis_count = 1;
    t.dmp.start_m = home;
    t.dmp.goal_m = goal;
    dds::borrow(t.dmp.weights, weights.data(), weights.size());
    dds::borrow(t.waypoints, waypoints.data(), waypoints.size());
  }
  TrajectorySample(const TrajectorySample&) = delete;
  TrajectorySample& operator=(const TrajectorySample&) = delete;
};

// arm-sim alone at 10x, with the probes its tests talk through.
struct LoneArm {
  DomainLease domain;
  dds::Participant participant{domain.id()};
  Probe<datethin_ServiceStatus> status{participant};
  Probe<datethin_TaskOutcome> outcomes{participant};
  dds::Writer<datethin_Trajectory> trajectories{participant};
  Process arm{bin_path("arm-sim"), {"--rate-factor", "10"}, domain.id()};

  // True once the arm has matched `writer` (its reader is up).
  template <class W>
  bool matched(const W& writer) {
    return writer.wait_for_matched(1, std::chrono::seconds(20));
  }
  std::optional<dds::Owned<datethin_TaskOutcome>> outcome_of(std::uint64_t task_id) {
    auto got = outcomes.collect(
        [&](const auto& v) {
          return std::any_of(v.begin(), v.end(),
                             [&](const auto& o) { return o->task_id == task_id; });
        },
        std::chrono::seconds(30));
    for (auto& o : got) {
      if (o->task_id == task_id) return std::move(o);
    }
    return std::nullopt;
  }
};

// A BunchTruth of one bottom-cluster spikelet with a fruitlet on each side of the cut of a
// trajectory to kGoalA, owning its sequences (as motion_services_test scores it).
struct TruthSample {
  std::vector<datethin_Fruitlet> fruitlets;
  std::vector<datethin_Spikelet> spikelets;
  datethin_BunchTruth t{};

  explicit TruthSample(std::uint64_t bunch_id) {
    const datethin_Vector3 b{kGoalA.x, kGoalA.y, kGoalA.z + kRemainingLengthCm * 0.01};
    fruitlets = {{{b.x, b.y, b.z - 0.05}, 0.01}, {{b.x, b.y, b.z - 0.25}, 0.01}};
    spikelets.resize(1);
    spikelets[0].cluster = 0;
    spikelets[0].length_m = 0.3;
    dds::borrow(spikelets[0].fruitlets, fruitlets.data(), fruitlets.size());
    t.header.source_time_ns = 1'000'000'000;
    t.bunch_id = bunch_id;
    t.seed = 7;
    t.whorl = datethin_WHORL_1;
    t.epoch = datethin_EPOCH_1;
    t.fruitlet_load = 2;
    t.remaining_length_cm = 14.0;
    t.target_fruitlets_per_spikelet = 12;
    t.target_fruits_left = 1;
    t.bundling_point_m = b;
    t.bunch_pose.position_m = b;
    t.bunch_pose.orientation = {1.0, 0.0, 0.0, 0.0};
    t.sway.pivot_m = {b.x, b.y, b.z + 0.4};
    t.sway.axis = {1.0, 0.0, 0.0};
    t.sway.period_s = 6.0;
    dds::borrow(t.spikelets, spikelets.data(), spikelets.size());
  }
  TruthSample(const TruthSample&) = delete;
  TruthSample& operator=(const TruthSample&) = delete;
};

}  // namespace datethin::testkit
