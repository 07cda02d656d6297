#pragma once
// The sensor-fusion node: pairs CameraFrame and SonarReading, runs perception, publishes
// TaskParameters, rejects bad input with a reason and a TaskOutcome, and disposes a task's
// TaskParameters instance once its TaskOutcome is seen. Never reads BunchTruth.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include "datethin/dds/node.hpp"
#include "datethin/vision/perception.hpp"

namespace datethin::fusion {

[[nodiscard]] runtime::ConfigSchema config_schema();

/// Task id of a live frame (bunch_id 0): bit 63 set, so it never meets a synthetic bunch id;
/// bits 39..62 the 24-bit FNV-1a hash of camera_id; bits 0..38 the frame sequence.
[[nodiscard]] std::uint64_t live_task_id(std::string_view camera_id, std::uint64_t frame_sequence);

class FusionNode {
 public:
  FusionNode(dds::ServiceNode& node, const runtime::Config& config);

 private:
  struct Sonar {
    double range_m{};
    double fruitlet_load{};
    Eigen::Vector3d position_base_m{Eigen::Vector3d::Zero()};
    std::int64_t source_time_ns{};
    std::int64_t received_monotonic_ns{};
    std::uint64_t bunch_id{};
  };
  struct Frame {
    std::uint64_t task_id{};
    std::uint64_t bunch_id{};
    std::string camera_id;
    std::uint64_t frame_sequence{};
    std::int64_t capture_time_ns{};
    datethin_Whorl whorl{datethin_WHORL_UNKNOWN};
    datethin_Epoch epoch{datethin_EPOCH_UNKNOWN};
    vision::PerceptionInput input;
    datethin_Pose camera_pose{};
    std::int64_t deadline_monotonic_ns{};
  };
  struct Task {
    std::uint32_t revision{0};
    std::int64_t last_capture_time_ns{};
    bool published{false};
  };

  void on_frame(const datethin_CameraFrame& frame);
  void on_sonar(const datethin_SonarReading& sonar);
  void on_outcome(const datethin_TaskOutcome& outcome);
  void tick();
  std::optional<Sonar> match(const Frame& frame);
  void process(Frame& frame, const Sonar& sonar);
  void refuse(std::string_view input, std::uint64_t task_id, std::uint64_t bunch_id, std::int64_t capture_time_ns,
              const std::string& reason);

  dds::ServiceNode& node_;
  double window_s_;
  double sonar_wait_s_;
  double sonar_keep_s_;
  std::size_t max_pending_;
  vision::FrameLimits limits_;
  vision::PerceptionParams params_;
  double min_range_m_;
  double max_range_m_;
  double max_sonar_range_m_;
  std::map<std::uint64_t, Sonar> sonar_by_bunch_;
  std::deque<Sonar> live_sonar_;
  std::deque<Frame> pending_;
  std::map<std::uint64_t, Task> tasks_;
  // Tasks whose outcome was seen (monotonic ns), kept for sonar_keep_s: a frame of such a task
  // that times out waiting for its (erased) sonar reading is dropped, not answered with a second
  // TaskOutcome.
  std::map<std::uint64_t, std::int64_t> ended_at_;
  dds::Reader<datethin_CameraFrame> frames_;
  dds::Reader<datethin_SonarReading> sonars_;
  dds::Reader<datethin_TaskOutcome> outcomes_in_;
  dds::Writer<datethin_TaskParameters> parameters_;
  dds::Writer<datethin_TaskOutcome> outcomes_;
};

}  // namespace datethin::fusion
