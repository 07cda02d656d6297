#pragma once
// Good task-chain samples that topic tests start from (and spoil, in the bad-input tests).
#include "datethin/dds/sample.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>

namespace datethin::testkit {

// A camera looking along base +x: image right = base -y, image down = base -z (w, x, y, z).
constexpr datethin_Quaternion kCameraLookingAlongX{0.5, -0.5, 0.5, -0.5};

// Thinning TaskParameters a 1st whorl / 1st epoch model maps (AS = 30 deg in the camera above).
inline dds::Owned<datethin_TaskParameters> thinning_task(std::uint64_t id, std::uint32_t revision,
                                                         datethin_Whorl whorl = datethin_WHORL_1) {
  dds::Owned<datethin_TaskParameters> t;
  t->task_id = id;
  t->revision = revision;
  t->kind = datethin_TASK_THINNING;
  t->bunch_id = id;
  t->whorl = whorl;
  t->epoch = datethin_EPOCH_1;
  t->fruitlet_load = 70;
  t->spikelet_length_cm = 40;
  t->spikelet_width_cm = 20;
  t->spikelet_angle_deg = 30;
  t->first_fruitlet_distance_cm = 10;
  t->bundling_point_m = {1.2, 0.1, 1.6};
  t->camera_pose.orientation = kCameraLookingAlongX;
  t->range_m = 1.0;
  t->quality_flags = 0;
  t->capture_time_ns = 123456789;
  return t;
}

// Goals near the shipped thinning approach's cut point (0.85, 0.12, 1.35), 1.15 m from the
// shoulder, well inside the HP6 reach (docs/robot.md, docs/motion.md).
constexpr datethin_Vector3 kGoalA{0.85, 0.12, 1.35};
constexpr datethin_Vector3 kGoalB{0.80, -0.10,
                                  1.45};  // reached from A without entering its kept strands
constexpr double kRemainingLengthCm = 15.0;

// A thinning task whose bunch hangs straight down from a bundling point above the goal.
inline datethin_MetaParameters thinning_meta(std::uint64_t task_id, datethin_Vector3 goal,
                                             double duration_s = 0.0) {
  datethin_MetaParameters m{};
  m.task_id = task_id;
  m.revision = 1;
  m.kind = datethin_TASK_THINNING;
  dds::set_string(m.model_id, "motion-test");
  m.in_domain = true;
  m.remaining_length_cm = kRemainingLengthCm;
  m.cut_direction = {0.0, 0.0, -1.0};
  m.goal_m = goal;
  m.bundling_point_m = {goal.x, goal.y, goal.z + kRemainingLengthCm * 0.01};
  m.duration_s = duration_s;
  return m;
}

inline double distance(const datethin_Vector3& a, const datethin_Vector3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}

// `rows` throws for `datethin-learn train --inputs r,alpha --outputs beta,h,R`: beta = 1.1 alpha,
// h = 1 + 0.1 r, R = 0.9 r + 0.1 (smooth, never zero), on a fixed design.
inline void write_throw_dataset(const std::filesystem::path& csv, int rows) {
  std::ofstream f(csv);
  f << "r,alpha,beta,h,R\n";
  for (int i = 0; i < rows; ++i) {
    const double r = 1.0 + 2.0 * ((i * 37) % rows) / rows,
                 alpha = -30.0 + 60.0 * ((i * 53) % rows) / rows;
    f << r << "," << alpha << "," << 1.1 * alpha << "," << 1.0 + 0.1 * r << "," << 0.9 * r + 0.1
      << "\n";
  }
}

}  // namespace datethin::testkit
