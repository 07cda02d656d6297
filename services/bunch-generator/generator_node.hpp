#pragma once
// The bunch-generator on DDS: publishes BunchTruth, SonarReading and CameraFrame for each bunch at
// --rate, keeps swaying bunches in view at the camera rate, waits for each bunch's TaskOutcome,
// disposes the bunch's truth once its outcome is seen, and stops when every outcome has arrived or
// timed out. Faults: a bunch whose frame no sensor-fusion received is offered again (bounded), and
// a restarted generator resumes its batch (docs/services.md, Faults and restarts). All handlers
// and timers run on the node's loop thread.

#include "ended_ledger.hpp"
#include "generator_config.hpp"
#include "samples.hpp"
#include "sway.hpp"

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/random.hpp"
#include "datethin/dds/node.hpp"
#include "datethin/runtime/refusal.hpp"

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
[[nodiscard]] std::optional<runtime::Refusal> check_task_outcome(
    const datethin_TaskOutcome& outcome);
[[nodiscard]] std::optional<runtime::Refusal> check_arm_state(const datethin_ArmState& state);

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
    double published_at_s = 0.0;  // elapsed runtime-clock seconds
    std::int64_t published_wall_ns = 0;
    bool timed_out = false;
    // Kept while frames repeat (sway); a still bunch needs none of it after its first frame.
    std::optional<bunch::Bunch> bunch;
    Eigen::Isometry3d rest_base_T_bunch{Eigen::Isometry3d::Identity()};
    SwayMotion sway;
    bunch::Engine sonar_noise;
    double next_frame_at_s = 0.0;
    // Re-offers: TaskParameters seen (sensor-fusion has the bunch), offers made, the last one's
    // time and the readers matched so far then (a reader that joins later may have missed it).
    bool reached_fusion = false;
    int offers = 0;
    double offered_at_s = 0.0;
    std::uint32_t frame_readers_seen = 0;
    std::uint32_t sonar_readers_seen = 0;
  };
  // What publish_bunch does with a bunch: all of it, its truth only (a restarted generator's bunch
  // already in flight downstream), or nothing (it ended before the restart).
  enum class Offer { full, truth_only, skip };

  void tick();
  bool ready_to_start();
  [[nodiscard]] std::optional<Eigen::Isometry3d> camera_pose_now() const;
  void publish_bunch(std::size_t index);
  [[nodiscard]] Offer offer_of(std::uint64_t id) const;
  void on_parameters(const datethin_TaskParameters& parameters);
  void reoffer_lost_frames();
  void fail_bunch(std::uint64_t id, const std::string& reason);
  void publish_view(LiveBunch& live, const bunch::Bunch& bunch,
                    const Eigen::Isometry3d& base_T_camera);
  void on_outcome(const datethin_TaskOutcome& outcome);
  void on_arm_state(const datethin_ArmState& state);
  void mark_ended(std::uint64_t bunch_id);  // arrived_, and the ledger on disk
  void dispose_truth(std::uint64_t bunch_id);
  void check_timeouts();
  void finish_if_done();
  void update_counters();

  dds::ServiceNode& node_;
  GeneratorSettings settings_;
  CaptureLabels labels_;
  SwaySettings sway_settings_;
  const dds::Writer<datethin_BunchTruth>& truth_writer_;
  const dds::Writer<datethin_CameraFrame>& frame_writer_;
  const dds::Writer<datethin_SonarReading>& sonar_writer_;
  const dds::Writer<datethin_TaskOutcome>& outcome_writer_;

  bunch::Engine mix_engine_;
  bunch::BunchRenderer renderer_;
  cv::Mat image_;
  ElapsedClock elapsed_;
  bool started_ = false;
  double start_at_s_ = 0.0;
  std::size_t next_index_ = 0;
  std::size_t slots_used_ = 0;  // bunches offered in full: the --rate schedule counts these
  // Resume after a restart: what the transient-local topics held when the settle time ended.
  std::int64_t resume_settled_monotonic_ns_ = 0;
  std::set<std::uint64_t> in_flight_before_;  // TaskParameters seen for a bunch without outcome
  std::uint64_t frame_sequence_ = 0;
  double next_wait_log_at_s_ = 0.0;

  std::optional<Eigen::Isometry3d> base_T_tool_;
  std::int64_t arm_state_received_monotonic_ns_ = 0;

  std::map<std::uint64_t, LiveBunch> pending_;
  std::set<std::uint64_t> arrived_;
  std::optional<EndedLedger> ledger_;  // the ended bunches on disk, for a restart
  std::set<std::uint64_t> failed_;
  bool finished_ = false;
};

}  // namespace datethin::generator
