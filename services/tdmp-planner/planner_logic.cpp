#include "planner_logic.hpp"

#include "datethin/dds/geometry.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/robot/throw_sim.hpp"
#include "datethin/runtime/task_book.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

namespace datethin::planner {

motion::KeepOut KeepOutRule::build(const Eigen::Vector3d& bundling_point_m,
                                   const Eigen::Vector3d& cut_direction,
                                   double remaining_length_m) const {
  const Eigen::Vector3d d = cut_direction.normalized();
  motion::KeepOut k;
  k.goal_clearance_m = goal_clearance_m;
  k.volumes.push_back(
      {bundling_point_m, bundling_point_m - rachis_length_m * d, rachis_radius_m, "rachis"});
  // The kept strands: a sphere at the bundling point when L leaves no room for a segment.
  const double kept_m = std::max(0.0, remaining_length_m - bunch_end_clearance_m);
  k.volumes.push_back(
      {bundling_point_m, bundling_point_m + kept_m * d, bunch_radius_m, "kept bunch"});
  return k;
}

runtime::Result<motion::CutPlan> plan_thinning(
    const motion::TdmpPlanner& planner, const PlanInput& in, const Eigen::Vector3d& start_m,
    const Eigen::Vector3d& start_velocity_mps, double tau_s, double dt_s, double settle_s,
    const motion::CutStroke& stroke, const motion::Workspace& workspace, bool stroke_only) {
  motion::CutRequest cut;
  cut.stroke_only = stroke_only;
  cut.start_m = start_m;
  cut.start_velocity_mps = start_velocity_mps;
  cut.cut_point_m = in.goal_m;
  cut.cut_direction = in.cut_direction;
  cut.side_reference_m = workspace.shoulder_m;  // the pre-cut point on the arm's side of the bunch
  cut.tau_s = tau_s;
  cut.dt_s = dt_s;
  cut.settle_s = settle_s;
  cut.tool_orientation = in.tool_orientation;
  return motion::plan_cut(planner, cut, stroke, workspace, in.keep_out);
}

runtime::Result<PlanInput> interpret(const datethin_MetaParameters& m, const InputRules& rules,
                                     const KeepOutRule& keep_out) {
  const auto invalid = [](std::string reason) {
    return runtime::Refusal(runtime::Stage::planner, runtime::RefusalCode::invalid_input,
                            std::move(reason));
  };
  PlanInput in;
  if (const auto field = dds::find_non_finite(m)) {
    return invalid("non-finite value in " + *field);
  }
  if (runtime::is_reserved_task_id(m.task_id))
    return runtime::reserved_task_id_refusal(runtime::Stage::planner);
  // Raw value first: an out-of-range enum from the wire must not be loaded as the enum type.
  if (const auto kind = dds::enum_raw(m.kind);
      kind != datethin_TASK_THINNING && kind != datethin_TASK_THROWING) {
    return invalid("unknown task kind " + std::to_string(kind));
  }
  if (const auto flight = dds::enum_raw(m.flight_model);
      flight != datethin_FLIGHT_BALLISTIC && flight != datethin_FLIGHT_ADAPTED) {
    return invalid("flight_model " + std::to_string(flight) + " is not a FlightModel");
  }
  in.kind = m.kind;
  const double default_tau =
      m.kind == datethin_TASK_THINNING ? rules.thinning_tau_s : rules.throwing_tau_s;
  in.tau_s = m.duration_s == 0.0 ? default_tau : m.duration_s;
  if (in.tau_s < rules.min_tau_s || in.tau_s > rules.max_tau_s) {
    return invalid(fmt::format("duration_s {:.3f} s outside [{:.3f}, {:.3f}] s", in.tau_s,
                               rules.min_tau_s, rules.max_tau_s));
  }
  if (m.kind == datethin_TASK_THINNING) {
    if (m.remaining_length_cm < 0.0 || m.remaining_length_cm > rules.max_remaining_length_cm) {
      return invalid(fmt::format("remaining_length_cm {:.2f} outside [0, {:.1f}] cm",
                                 m.remaining_length_cm, rules.max_remaining_length_cm));
    }
    const Eigen::Vector3d dir = dds::to_eigen(m.cut_direction);
    if (std::abs(dir.norm() - 1.0) > rules.unit_tolerance) {
      return invalid(fmt::format("cut_direction is not a unit vector (norm {:.4f})", dir.norm()));
    }
    const Eigen::Vector3d bundling = dds::to_eigen(m.bundling_point_m);
    const double length_m = m.remaining_length_cm * 0.01;
    in.goal_m = dds::to_eigen(m.goal_m);
    const double mismatch = (in.goal_m - (bundling + length_m * dir.normalized())).norm();
    if (mismatch > rules.goal_consistency_m) {
      return invalid(fmt::format(
          "goal_m is {:.4f} m from bundling_point_m + L * cut_direction (allowed {:.4f} m)",
          mismatch, rules.goal_consistency_m));
    }
    in.cut_direction = dir.normalized();
    in.keep_out = keep_out.build(bundling, dir, length_m);
    // The blade's normal along the cut direction: the cut plane is normal to AS (DESIGN 4.0).
    in.tool_orientation =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), dir.normalized());
  } else {
    if (!(m.throw_radius_m > 0.0)) {
      return invalid(fmt::format("throw_radius_m {:.3f} must be > 0", m.throw_radius_m));
    }
    in.goal_m = robot::throw_end_point(m.throw_angle_deg, m.throw_height_m, m.throw_radius_m);
  }
  return in;
}

void PlanChain::published(const Entry& entry) {
  for (Entry& e : entries_) {
    if (e.task_id == entry.task_id) {
      e = entry;
      return;
    }
  }
  entries_.push_back(entry);
}

void PlanChain::ended(std::uint64_t task_id) {
  std::erase_if(entries_, [&](const Entry& e) { return e.task_id == task_id; });
}

const PlanChain::Entry* PlanChain::find(std::uint64_t task_id) const {
  for (const Entry& e : entries_) {
    if (e.task_id == task_id) return &e;
  }
  return nullptr;
}

Eigen::Vector3d PlanChain::next_start(const std::optional<Eigen::Vector3d>& arm_tool_m,
                                      const Eigen::Vector3d& fallback_m) const {
  if (!entries_.empty()) return entries_.back().end_m;
  return arm_tool_m.value_or(fallback_m);
}

}  // namespace datethin::planner
