#pragma once
// The thinning motion (docs/motion.md section 8): a Tight DMP approach to a pre-cut point beside
// the bunch, a short stroke in the cut plane into the cut point, a dwell there while the blade
// closes, and a retreat back out to the pre-cut point. One Trajectory holds all of it, on one time
// grid; the cut is the end of the dwell (cut_index, trajectory.hpp).
//
//   pre-cut point  P = C + offset_m * n,  n = the unit component of (side_reference - C) normal to
//                  the bunch axis d (the cut direction): P lies in the cut plane through C, on the
//                  arm's side of the bunch, away from the strands that stay.
//   approach       TDMP from the start to P over tau (the learned shape, adapted to start and P)
//   stroke         quintic from the DMP's final state (position, velocity, acceleration) to C at
//                  rest over stroke_s: along -n, inside the cut plane
//   dwell          dwell_s at rest on C
//   retreat        quintic from C to P over retreat_s (rest to rest), then settle_s at rest on P:
//                  the next task starts outside this bunch

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>

#include "datethin/motion/safety.hpp"
#include "datethin/motion/tdmp.hpp"
#include "datethin/runtime/refusal.hpp"

namespace datethin::motion {

struct CutStroke {
  double offset_m = 0.12;  ///< |pre-cut point - cut point|, in the cut plane
  double stroke_s = 0.5;   ///< pre-cut point -> cut point
  double dwell_s = 0.1;    ///< at rest on the cut point; the cut is at its end
  double retreat_s = 0.5;  ///< cut point -> pre-cut point
};

struct CutRequest {
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_velocity_mps =
      Eigen::Vector3d::Zero();  ///< non-zero when re-planning mid-approach
  Eigen::Vector3d cut_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d cut_direction =
      -Eigen::Vector3d::UnitZ();  ///< the bunch axis, from the bundling point outward
  Eigen::Vector3d side_reference_m{
      0.0, 0.0, 0.45};  ///< the pre-cut point lies on this point's side (the shoulder)
  double tau_s = 2.0;   ///< the TDMP approach (stroke_only: the stroke)
  /// Re-plan inside the stroke (the approach is over): no TDMP, the stroke runs from the start
  /// state straight to the cut point over tau_s, then the dwell, the retreat and the settling as
  /// usual.
  bool stroke_only = false;
  double dt_s = 0.01;
  double settle_s = 0.3;  ///< at rest on the pre-cut point after the retreat
  Eigen::Quaterniond tool_orientation = Eigen::Quaterniond::Identity();
};

struct CutPlan : Plan {
  Eigen::Vector3d pre_cut_m = Eigen::Vector3d::Zero();  ///< also where the trajectory ends
  double approach_end_s =
      0.0;                    ///< end of the TDMP segment, start of the stroke (0 for stroke_only)
  double stroke_end_s = 0.0;  ///< the stroke reaches the cut point, the dwell begins
  double cut_time_s = 0.0;    ///< end of the dwell (the waypoint cut_index finds)
};

/// Unit vector normal to the bunch axis `cut_direction`, towards `side_reference_m` from the cut
/// point. When the reference lies on the axis (no such component), the horizontal normal
/// d x z (or d x x for a vertical axis) is used. Precondition: cut_direction non-zero.
Eigen::Vector3d cut_side(const Eigen::Vector3d& cut_point_m, const Eigen::Vector3d& cut_direction,
                         const Eigen::Vector3d& side_reference_m);

/// Plans the whole thinning motion and checks it like plan_and_check: the cut point and the pre-cut
/// point inside the workspace, every waypoint inside it, no waypoint in the keep-out volume (the
/// ones within goal_clearance_m of the cut point exempt). The refusal (Stage::motion) otherwise.
runtime::Result<CutPlan> plan_cut(const TdmpPlanner& planner, const CutRequest& request,
                                  const CutStroke& stroke,
                                  const std::optional<Workspace>& workspace,
                                  const std::optional<KeepOut>& keep_out);

}  // namespace datethin::motion
