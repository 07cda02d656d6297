#pragma once
// The sensor-fusion logic without DDS: pairs CameraFrame and SonarReading (by bunch id, or by
// source time for a live feed), runs perception, numbers the revisions of each task, rejects bad
// input with a reason, and forgets a task when its TaskOutcome is seen. Every call says what the
// node is to publish (FusionEvents); time comes in as an argument, so tests need no clock.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "datethin.h"
#include "datethin/dds/input_refusal.hpp"
#include "datethin/runtime/config.hpp"
#include "datethin/runtime/refusal.hpp"
#include "datethin/runtime/task_book.hpp"
#include "datethin/vision/frame.hpp"
#include "datethin/vision/perception.hpp"

namespace datethin::fusion {

[[nodiscard]] runtime::ConfigSchema config_schema();

/// Task id of a live frame (bunch_id 0): bit 63 set, so it never meets a synthetic bunch id;
/// bits 39..62 the 24-bit FNV-1a hash of camera_id; bits 0..38 the frame sequence.
[[nodiscard]] std::uint64_t live_task_id(std::string_view camera_id, std::uint64_t frame_sequence);
/// The task a frame belongs to: its bunch id, else its live_task_id.
[[nodiscard]] std::uint64_t task_id_of(const datethin_CameraFrame& frame);

struct FusionConfig {
  double pairing_window_s{0.2};
  double sonar_wait_s{1.0};
  double sonar_keep_s{30.0};
  std::size_t max_pending_frames{16};
  vision::FrameLimits limits{};
  double min_plausible_range_m{0.3};
  double max_plausible_range_m{5.0};
  double max_sonar_range_m{50.0};
};
/// The config keys of config_schema() in one struct.
[[nodiscard]] FusionConfig fusion_config(const runtime::Config& config);

/// What one call asks the node to do, in this order: publish `parameters`, refuse `rejections`,
/// dispose the TaskParameters instances of `disposed`.
struct FusionEvents {
  std::vector<datethin_TaskParameters> parameters;
  /// "CameraFrame" or "SonarReading"; with the task's outcome (STATUS_REJECTED, STAGE_FUSION) when
  /// a task exists for it.
  std::vector<dds::InputRefusal> rejections;
  std::vector<std::uint64_t> disposed;
};

class FusionLogic {
 public:
  explicit FusionLogic(FusionConfig config, vision::PerceptionParams params = {});

  /// `now_ns` is a monotonic time (the node's steady clock) for waiting and keeping; pairing uses
  /// the samples' header.source_time_ns.
  FusionEvents on_frame(const datethin_CameraFrame& frame, std::int64_t now_ns);
  FusionEvents on_sonar(const datethin_SonarReading& sonar, std::int64_t now_ns);
  FusionEvents on_outcome(const datethin_TaskOutcome& outcome, std::int64_t now_ns);
  /// Rejects frames that waited sonar_wait_s in vain; forgets readings older than sonar_keep_s.
  FusionEvents tick(std::int64_t now_ns);

  [[nodiscard]] std::size_t pending_frames() const { return pending_.size(); }
  [[nodiscard]] std::size_t tasks_in_flight() const { return tasks_.open_count(); }
  [[nodiscard]] const FusionConfig& config() const { return config_; }

 private:
  struct Sonar {
    double range_m{};
    double fruitlet_load{};
    Eigen::Vector3d position_base_m{Eigen::Vector3d::Zero()};
    std::int64_t source_time_ns{};
    std::int64_t received_ns{};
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
    std::int64_t deadline_ns{};
  };
  struct Task {
    std::uint32_t revision{0};  ///< of the last TaskParameters published
  };

  std::optional<Sonar> match(const Frame& frame) const;
  // The frame's pixels decoded (borrowing the sample's where it can), or why they cannot be.
  [[nodiscard]] runtime::Result<vision::DecodedFrame> decode(const datethin_CameraFrame& f) const;
  // Why a frame of an estimated task is refused (captured at or before the last estimate).
  [[nodiscard]] std::optional<runtime::Refusal> stale_frame(const Frame& frame) const;
  // Queues a frame until its sonar reading comes; the oldest is refused when the queue is full.
  void wait_for_sonar(Frame frame, FusionEvents& events);
  void process(Frame& frame, const Sonar& sonar, FusionEvents& events);
  void refuse(std::string_view input, std::uint64_t task_id, std::uint64_t bunch_id,
              std::int64_t capture_time_ns, runtime::Refusal refusal, FusionEvents& events) const;

  FusionConfig config_;
  vision::PerceptionParams params_;
  std::map<std::uint64_t, Sonar> sonar_by_bunch_;
  std::deque<Sonar> live_sonar_;
  std::deque<Frame> pending_;
  /// Tasks with a published estimate, ordered by capture time: a frame captured at or before the
  /// task's last estimate is stale.
  runtime::TaskBook<std::int64_t, Task> tasks_;
  // Tasks whose outcome was seen (monotonic ns), kept for sonar_keep_s: a frame of such a task that
  // was still in flight (a swaying bunch) and then waits in vain for its erased sonar reading is
  // dropped, not answered with a second TaskOutcome.
  std::map<std::uint64_t, std::int64_t> ended_at_ns_;
};

}  // namespace datethin::fusion
