#pragma once
// Reads a recording of the main job into what the summary and the report need: the chain records
// (chain.hpp), a few camera frames to draw on (the first bunch of each whorl x epoch), the planned
// paths of every trajectory, the arm's executed tool path per task, and the goals and cuts.
// Samples are decoded with the contract's CDR helpers (datethin/dds/raw.hpp).
#include "chain.hpp"

#include "datethin/vision/frame.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace datethin::report {

struct ExampleFrame {
  std::uint64_t bunch_id = 0;
  std::uint64_t frame_sequence = 0;
  int whorl = 0, epoch = 0;
  cv::Mat bgr;
  bool grey = false;
  vision::CameraIntrinsics intrinsics;
  Eigen::Isometry3d base_T_camera = Eigen::Isometry3d::Identity();
};

struct SonarRecord {
  double range_m = 0.0;
  Eigen::Vector3d sensor_position_m = Eigen::Vector3d::Zero();
};

struct PlannedPath {
  std::uint32_t revision = 0;
  bool replanned = false;
  std::int64_t start_time_ns = 0;
  std::vector<Eigen::Vector3d> points_m;
};

struct TaskGeometry {
  std::optional<Eigen::Vector3d> bundling_point_m;  // newest TaskParameters
  std::optional<Eigen::Vector3d> goal_m;            // newest MetaParameters
  std::optional<Eigen::Vector3d> cut_position_m;    // TaskOutcome
  std::uint32_t revisions = 0;                      // TaskParameters revisions seen
};

// BunchTruth's pendulum, for the cut error against a moving bunch (docs/bunch-generator.md).
struct SwayRecord {
  Eigen::Vector3d pivot_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double amplitude_deg = 0, period_s = 1, phase_rad = 0;
  std::int64_t start_time_ns = 0;
  Eigen::Vector3d bundling_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d hanging_direction = -Eigen::Vector3d::UnitZ();  // unit, rest pose
  // Rest-pose point moved to time t (source clock ns).
  [[nodiscard]] Eigen::Vector3d at(const Eigen::Vector3d& rest_point_m, std::int64_t t_ns) const;
};

struct RunData {
  ChainBook book;
  std::vector<ExampleFrame> frames;
  std::map<std::pair<std::uint64_t, std::uint64_t>, SonarRecord>
      sonar;                                                       // (bunch id, frame sequence)
  std::map<std::uint64_t, std::vector<PlannedPath>> planned;       // per task, in arrival order
  std::map<std::uint64_t, std::vector<Eigen::Vector3d>> executed;  // tool positions while active
  std::map<std::uint64_t, std::vector<std::int64_t>>
      executed_source_ns;  // their ArmState source times
  std::map<std::uint64_t, TaskGeometry> geometry;
  std::map<std::uint64_t, SwayRecord> sway;  // per bunch id, when its amplitude is not zero
  std::map<std::uint64_t, std::int64_t> outcome_source_ns;  // per task
  std::map<std::string, std::uint64_t> samples_per_topic;
  // Per topic: the recorder's receive time - the producer's header.wall_time_ns, ms (one machine,
  // CLOCK_REALTIME): what DDS delivery costs a reader, to set beside the ddsperf floor.
  std::map<std::string, std::vector<double>> transit_to_recorder_ms;
  // Planning throughput: distinct tasks with a Trajectory over the wall time from the first
  // CameraFrame to the last Trajectory (the stack's pace, not the arms').
  std::int64_t first_frame_wall_ns = 0, last_trajectory_wall_ns = 0;
  std::set<std::uint64_t> planned_tasks;
  std::uint64_t undecodable = 0;
};

// When the cut of a task happened (source clock ns): the ArmState sample of the task whose tool
// position is closest to the outcome's cut position (the arm dwells on the cut point, then
// retreats, so the outcome comes later); the outcome's time when no ArmState of it was recorded.
[[nodiscard]] std::optional<std::int64_t> cut_source_ns(const RunData& run, std::uint64_t task_id);

// Throws recording::RecordingError when the file cannot be opened.
[[nodiscard]] RunData read_run(const std::string& path);

}  // namespace datethin::report
