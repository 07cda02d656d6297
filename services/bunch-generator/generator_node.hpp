#pragma once
// The bunch-generator on DDS: publishes BunchTruth, SonarReading and CameraFrame for each bunch at
// --rate, keeps swaying bunches in view at the camera rate, waits for each bunch's TaskOutcome,
// disposes the bunch's truth once its outcome is seen, and stops when every outcome has arrived or
// timed out. Faults: a bunch whose frame no sensor-fusion received is offered again (bounded), and
// a restarted generator resumes its batch (docs/services.md, Faults and restarts). The policy is
// GeneratorLogic's; the node wires it to DDS, builds and renders the bunches, writes the samples it
// asks for and keeps the ended ledger. All handlers and timers run on the node's loop thread.

#include "ended_ledger.hpp"
#include "generator_config.hpp"
#include "generator_logic.hpp"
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
#include <string>

namespace datethin::generator {

class BunchGeneratorNode {
 public:
  BunchGeneratorNode(dds::ServiceNode& node, GeneratorSettings settings);
  // The exit code once node.run() has returned: 0 all outcomes arrived (or stopped by a signal),
  // kExitOutcomesMissing when some timed out, 1 when a bunch could not be built.
  [[nodiscard]] int exit_code() const { return logic_.exit_code(); }
  void log_pending_on_stop() const;

 private:
  // What renders the frames of a bunch the logic keeps offering (sway, re-offers).
  struct Rendering {
    bunch::Bunch bunch;
    Eigen::Isometry3d rest_base_T_bunch{Eigen::Isometry3d::Identity()};
    SwayMotion sway;
    bunch::Engine sonar_noise;
  };

  void tick();
  [[nodiscard]] Instant now(double elapsed_s) const;
  [[nodiscard]] Readers readers() const;
  [[nodiscard]] ReaderCounts readers_ever() const;
  void apply(const GeneratorEvents& events);
  void apply_one(const GeneratorEvent& event);
  void publish_bunch(const BunchOffer& offer);
  void publish_frame(const FrameOffer& offer);
  void publish_failure(const BunchFailure& failure);
  void publish_view(std::uint64_t bunch_id, Rendering& rendering,
                    const Eigen::Isometry3d& base_T_camera);
  void record_ended(std::uint64_t bunch_id);  // the ledger on disk

  dds::ServiceNode& node_;
  const GeneratorSettings settings_;
  CaptureLabels labels_;
  SwaySettings sway_settings_;
  const dds::Writer<datethin_BunchTruth>& truth_writer_;
  const dds::Writer<datethin_CameraFrame>& frame_writer_;
  const dds::Writer<datethin_SonarReading>& sonar_writer_;
  const dds::Writer<datethin_TaskOutcome>& outcome_writer_;
  EndedLedger ledger_;  // the ended bunches on disk, for a restart
  GeneratorLogic logic_;

  bunch::BunchRenderer renderer_;
  cv::Mat image_;
  ElapsedClock elapsed_;
  std::uint64_t frame_sequence_ = 0;
  std::map<std::uint64_t, Rendering> renderings_;
};

}  // namespace datethin::generator
