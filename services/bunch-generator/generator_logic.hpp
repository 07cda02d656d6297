#pragma once
// The bunch-generator's batch policy without DDS: the start (readers, the settle after a restart),
// the --rate schedule (held while an arm camera has no fresh ArmState), which bunches a restarted
// batch offers in full, truth only or not at all, the sway frames, the re-offers of frames no
// sensor-fusion received, failed bunches, the TaskOutcome verdicts, the outcome timeouts and the
// end of the batch. Every call returns what the node is to do, in order (GeneratorEvents); times
// and the reader counts only DDS knows come in as arguments, so tests need no clock and no topics.
// BunchGeneratorNode builds, renders and writes the samples and keeps the ended ledger.

#include "generator_config.hpp"

#include "datethin.h"
#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/random.hpp"
#include "datethin/dds/input_refusal.hpp"
#include "datethin/runtime/log.hpp"
#include "datethin/runtime/refusal.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace datethin::generator {

// With --mix, the combination of the next bunch: uniform over the nine, one call of the run's mix
// engine per bunch, in bunch order.
[[nodiscard]] std::pair<bunch::Whorl, bunch::Epoch> draw_combination(bunch::Engine& mix_engine);
// The run's mix engine: a stream of its own from the run seed.
[[nodiscard]] bunch::Engine batch_mix_engine(std::uint64_t run_seed);

// Why an incoming sample is refused; nullopt when it is acceptable.
[[nodiscard]] std::optional<runtime::Refusal> check_task_outcome(
    const datethin_TaskOutcome& outcome);
[[nodiscard]] std::optional<runtime::Refusal> check_arm_state(const datethin_ArmState& state);

// When a call happens: elapsed runtime-clock seconds (ElapsedClock), monotonic and wall ns.
struct Instant {
  double elapsed_s = 0.0;
  std::int64_t monotonic_ns = 0;
  std::int64_t wall_ns = 0;
};

// Readers of the node's writers: matched now (`current_count`) or ever (`total_count`).
struct ReaderCounts {
  std::uint32_t frame = 0;
  std::uint32_t sonar = 0;
  std::uint32_t truth = 0;
};
struct Readers {
  ReaderCounts matched;
  ReaderCounts ever;
};

using runtime::LogLine;
// node.error: the log at error level and ServiceStatus.last_error.
struct ErrorReport {
  std::string message;
};
struct CounterAdd {
  std::string name;  // add 1
};
struct CounterSet {
  std::string name;
  std::uint64_t value = 0;
};
// Build bunch `index` and write its truth, then (`base_T_camera` set) its sonar reading and frame;
// once written, log it and add `counters`. A bunch that cannot be built or written goes back to
// on_bunch_not_published. `keep_for_frames`: later frames of it will be asked for.
struct BunchOffer {
  std::size_t index = 0;
  std::uint64_t bunch_id = 0;
  std::uint64_t seed = 0;
  bunch::Whorl whorl = bunch::Whorl::first;
  bunch::Epoch epoch = bunch::Epoch::first;
  std::optional<Eigen::Isometry3d> base_T_camera;  // nullopt: truth only
  bool keep_for_frames = false;
  std::vector<std::string> counters;
};
// Another sonar reading and frame of a kept bunch, seen from `base_T_camera`.
struct FrameOffer {
  std::uint64_t bunch_id = 0;
  Eigen::Isometry3d base_T_camera{Eigen::Isometry3d::Identity()};
};
// Write the generator's FAILED outcome and report with on_failure_written whether it was written.
struct BunchFailure {
  datethin_TaskOutcome outcome{};
};
// Record in the ended ledger (a restart skips it).
struct EndedBunch {
  std::uint64_t bunch_id = 0;
};
// Dispose and unregister the bunch's BunchTruth instance.
struct TruthDisposal {
  std::uint64_t bunch_id = 0;
};
// No frame of the bunch is asked for again: what renders it can go.
struct FramesDone {
  std::uint64_t bunch_id = 0;
};
struct StateChange {
  datethin_ServiceState state = datethin_SERVICE_RUNNING;
};
struct Stop {};

using GeneratorEvent = std::variant<LogLine, ErrorReport, dds::InputRefusal, CounterAdd, CounterSet,
                                    BunchOffer, FrameOffer, BunchFailure, EndedBunch, TruthDisposal,
                                    FramesDone, StateChange, Stop>;
// What one call asks the node to do, to be done in this order.
using GeneratorEvents = std::vector<GeneratorEvent>;

// A generator behind its schedule (rendering slower than the rate) catches up a few frames per
// tick, not all of them at once: each frame is rendered and written before the node's loop takes
// its readers again, and a tick of hundreds of overdue frames left the TaskOutcomes untaken for
// tens of seconds, so no truth was disposed and the readers' instance limits filled.
inline constexpr std::size_t kMaxFramesPerTick = 2;

class GeneratorLogic {
 public:
  // `ended_before_restart`: the ended ledger's bunches; a resumed batch does not offer those of
  // its ids again. `mix_engine` draws the --mix combinations (batch_mix_engine).
  GeneratorLogic(GeneratorSettings settings, bunch::Engine mix_engine,
                 const std::set<std::uint64_t>& ended_before_restart);

  // One 10 ms tick, in two calls: tick() starts the batch and asks for what is due (bunches, sway
  // frames, re-offers, failures, timeouts); once the node has done that (reporting back what it
  // could not build or write), end_tick() sets the counters and ends the batch when nothing is
  // left. Neither does anything once the batch finished.
  GeneratorEvents tick(const Instant& now, const Readers& readers);
  GeneratorEvents end_tick();

  GeneratorEvents on_outcome(const datethin_TaskOutcome& outcome);
  GeneratorEvents on_parameters(const datethin_TaskParameters& parameters);
  GeneratorEvents on_arm_state(const datethin_ArmState& state, std::int64_t monotonic_ns);

  // What the node reports back: a BunchOffer it could not build or write (`what` says why), the
  // FAILED outcome of a BunchFailure written or not, and the readers-ever counts it read when it
  // wrote a frame of a bunch (a reader that joins later may have missed it).
  GeneratorEvents on_bunch_not_published(std::uint64_t bunch_id, const std::string& what);
  GeneratorEvents on_failure_written(std::uint64_t bunch_id, bool written);
  void on_frame_written(std::uint64_t bunch_id, const ReaderCounts& readers_ever);

  // The counters of ServiceStatus that say where the batch is.
  [[nodiscard]] GeneratorEvents counters() const;
  // 0 when every outcome arrived (or the batch was stopped by a signal), kExitOutcomesMissing when
  // some timed out, 1 when a bunch could not be published.
  [[nodiscard]] int exit_code() const;
  // The log line for a batch stopped before it finished; nullopt once it finished.
  [[nodiscard]] std::optional<LogLine> pending_on_stop() const;

  [[nodiscard]] bool started() const { return started_; }
  [[nodiscard]] bool finished() const { return finished_; }
  [[nodiscard]] std::size_t ended() const { return arrived_.size(); }
  [[nodiscard]] std::size_t pending() const { return pending_.size(); }
  [[nodiscard]] const GeneratorSettings& settings() const { return settings_; }

 private:
  struct LiveBunch {
    double published_at_s = 0.0;  // elapsed runtime-clock seconds
    std::int64_t published_wall_ns = 0;
    bool timed_out = false;
    // Frames repeat (sway) or may be offered again (until sensor-fusion has the bunch).
    bool frames_kept = false;
    double next_frame_at_s = 0.0;
    // Re-offers: TaskParameters seen (sensor-fusion has the bunch), offers made, the last one's
    // time and the readers matched so far then (a reader that joins later may have missed it).
    bool reached_fusion = false;
    int offers = 0;
    double offered_at_s = 0.0;
    ReaderCounts readers_seen;
  };
  // What a bunch of the batch gets: all of it, its truth only (a restarted generator's bunch
  // already in flight downstream), or nothing (it ended before the restart).
  enum class Offer { full, truth_only, skip };

  bool ready_to_start(const Instant& now, const Readers& readers, GeneratorEvents& events);
  bool start(const Instant& now, const Readers& readers, GeneratorEvents& events);
  void schedule(const Instant& now, const Readers& readers, GeneratorEvents& events);
  [[nodiscard]] std::optional<Eigen::Isometry3d> camera_pose(std::int64_t monotonic_ns) const;
  [[nodiscard]] bool in_batch(std::uint64_t id) const;
  [[nodiscard]] Offer offer_of(std::uint64_t id) const;
  void offer_bunch(std::size_t index, const Instant& now, const Readers& readers,
                   GeneratorEvents& events);
  void offer_frame(std::uint64_t id, LiveBunch& live, const Eigen::Isometry3d& base_T_camera,
                   const Readers& readers, GeneratorEvents& events);
  void sway_frames(const Instant& now, const Readers& readers, GeneratorEvents& events);
  void reoffer_lost_frames(const Instant& now, const Readers& readers, GeneratorEvents& events);
  void fail_bunch(std::uint64_t id, const std::string& reason, GeneratorEvents& events);
  [[nodiscard]] std::optional<GeneratorEvents> verdict_before_pending(
      const datethin_TaskOutcome& outcome);
  void end_bunch(std::uint64_t id, GeneratorEvents& events);
  void check_timeouts(const Instant& now, GeneratorEvents& events);
  void finish_if_done(GeneratorEvents& events);

  GeneratorSettings settings_;
  bunch::Engine mix_engine_;
  bool started_ = false;
  double start_at_s_ = 0.0;
  double now_s_ = 0.0;  // of the last tick: a frame's offer time
  std::size_t next_index_ = 0;
  std::size_t slots_used_ = 0;  // bunches offered in full: the --rate schedule counts these
  // Resume after a restart: what the transient-local topics held when the settle time ended.
  std::int64_t resume_settled_monotonic_ns_ = 0;
  std::set<std::uint64_t> in_flight_before_;  // TaskParameters seen for a bunch without outcome
  double next_wait_log_at_s_ = 0.0;

  std::optional<Eigen::Isometry3d> base_T_tool_;
  std::int64_t arm_state_received_monotonic_ns_ = 0;

  std::map<std::uint64_t, LiveBunch> pending_;
  std::set<std::uint64_t> arrived_;
  std::set<std::uint64_t> failed_;
  bool finished_ = false;
};

}  // namespace datethin::generator
