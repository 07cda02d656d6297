#pragma once
// The bunch-generator on DDS: publishes BunchTruth, SonarReading and CameraFrame for each bunch at
// --rate, keeps swaying bunches in view at the camera rate, waits for each bunch's TaskOutcome,
// disposes the bunch's truth once its outcome is seen, and stops when every outcome has arrived or
// timed out. All handlers and timers run on the node's loop thread.

#include "generator_config.hpp"
#include "samples.hpp"
#include "sway.hpp"

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/random.hpp"
#include "datethin/dds/node.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace datethin::generator {

// With --mix, the combination of the next bunch: uniform over the nine, one call of the run's mix
// engine per bunch, in bunch order.
[[nodiscard]] std::pair<bunch::Whorl, bunch::Epoch> draw_combination(bunch::Engine& mix_engine);

// Why an incoming sample is refused; nullopt when it is acceptable.
[[nodiscard]] std::optional<std::string> check_task_outcome(const datethin_TaskOutcome& outcome);
[[nodiscard]] std::optional<std::string> check_arm_state(const datethin_ArmState& state);

class BunchGeneratorNode {
 public:
  BunchGeneratorNode(dds::ServiceNode& node, GeneratorSettings settings);
  // The exit code once node.run() has returned: 0 all outcomes arrived (or stopped by a signal),
  // kExitOutcomesMissing when some timed out, 1 when a bunch could not be built.
  [[nodiscard]] int exit_code() const;
  void log_pending_on_stop() const;

 private:
  struct LiveBunch {
    std::uint64_t id = 0;
    double published_at_s = 0.0;       // elapsed runtime-clock seconds
    std::int64_t published_wall_ns = 0;
    bool timed_out = false;
    // Kept while frames repeat (sway); a still bunch needs none of it after its first frame.
    std::optional<bunch::Bunch> bunch;
    Eigen::Isometry3d rest_base_T_bunch{Eigen::Isometry3d::Identity()};
    SwayMotion sway;
    bunch::Engine sonar_noise;
    double next_frame_at_s = 0.0;
  };

  void tick();
  bool ready_to_start();
  [[nodiscard]] std::optional<Eigen::Isometry3d> camera_pose_now() const;
  void publish_bunch(std::size_t index);
  void publish_view(LiveBunch& live, const bunch::Bunch& bunch, const Eigen::Isometry3d& base_T_camera);
  void on_outcome(const datethin_TaskOutcome& outcome);
  void on_arm_state(const datethin_ArmState& state);
  void dispose_truth(std::uint64_t bunch_id);
  void check_timeouts();
  void finish_if_done();
  void update_counters();

  dds::ServiceNode& node_;
  GeneratorSettings settings_;
  CaptureLabels labels_;
  SwaySettings sway_settings_;
  // Declared after node_: destroyed before the participant goes.
  dds::Writer<datethin_BunchTruth> truth_writer_;
  dds::Writer<datethin_CameraFrame> frame_writer_;
  dds::Writer<datethin_SonarReading> sonar_writer_;
  dds::Reader<datethin_TaskOutcome> outcome_reader_;
  std::optional<dds::Reader<datethin_ArmState>> arm_reader_;

  bunch::Engine mix_engine_;
  bunch::BunchRenderer renderer_;
  cv::Mat image_;
  ElapsedClock elapsed_;
  bool started_ = false;
  double start_at_s_ = 0.0;
  std::size_t next_index_ = 0;
  std::uint64_t frame_sequence_ = 0;
  double next_wait_log_at_s_ = 0.0;

  std::optional<Eigen::Isometry3d> base_T_tool_;
  std::int64_t arm_state_received_monotonic_ns_ = 0;

  std::map<std::uint64_t, LiveBunch> pending_;
  std::set<std::uint64_t> arrived_;
  std::set<std::uint64_t> failed_;
  bool finished_ = false;
};

}  // namespace datethin::generator
