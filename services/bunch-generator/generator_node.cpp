#include "generator_node.hpp"

#include "datethin/bunch/dataset.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/bunch/sonar.hpp"
#include "datethin/dds/checks.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/runtime/log.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace datethin::generator {
namespace {

// Salts that give each purpose its own stream from a bunch's (or the run's) seed.
constexpr std::uint64_t kMixSalt = 0x4D49582D434F4D42ULL;   // the run's combination draws
constexpr std::uint64_t kSwaySalt = 0x5357415950484153ULL;  // a bunch's sway phase
constexpr std::uint64_t kSonarSalt = 0x50A4ULL;  // a bunch's sonar noise (as docs/bunch-model.md)
constexpr std::uint64_t kClutterSalt =
    0xBAC6A0D5ULL;  // the background, as the dataset writer draws it

constexpr auto kTickPeriod = std::chrono::milliseconds(10);
constexpr double kWaitLogPeriodS = 5.0;
// After a restart, wall time for the transient-local history (TaskOutcome, TaskParameters) to
// arrive from the matched writers before the batch resumes.
constexpr std::int64_t kResumeSettleNs = 1'500'000'000;

std::uint32_t readers_ever(dds_entity_t writer) {
  dds_publication_matched_status_t st{};
  (void)dds_get_publication_matched_status(writer, &st);
  return st.total_count;
}

std::string join_ids(const std::vector<std::uint64_t>& ids) {
  std::string out;
  for (const auto id : ids) out += (out.empty() ? "" : ",") + std::to_string(id);
  return out.empty() ? "none" : out;
}

}  // namespace

std::pair<bunch::Whorl, bunch::Epoch> draw_combination(bunch::Engine& mix_engine) {
  const int index = std::min(8, static_cast<int>(bunch::uniform01(mix_engine) * 9.0));
  return {static_cast<bunch::Whorl>(index / 3 + 1), static_cast<bunch::Epoch>(index % 3 + 1)};
}

std::optional<runtime::Refusal> check_task_outcome(const datethin_TaskOutcome& o) {
  if (auto refused = dds::check_task_outcome(o)) return refused;
  if (o.bunch_id != 0 && o.bunch_id != o.task_id) {
    return runtime::Refusal(runtime::Stage::generator, runtime::RefusalCode::invalid_input,
                            "bunch_id " + std::to_string(o.bunch_id) + " differs from task_id " +
                                std::to_string(o.task_id) +
                                " (task_id = bunch_id for synthetic bunches)");
  }
  return std::nullopt;
}

std::optional<runtime::Refusal> check_arm_state(const datethin_ArmState& s) {
  return dds::check_arm_state(s);
}

BunchGeneratorNode::BunchGeneratorNode(dds::ServiceNode& node, GeneratorSettings settings)
    : node_(node),
      settings_(std::move(settings)),
      labels_{settings_.camera_id, settings_.sonar_id, settings_.tree_label, settings_.row_label},
      sway_settings_{settings_.sway ? settings_.sway_amplitude_deg : 0.0, settings_.sway_period_s,
                     settings_.sway_axis_azimuth_deg, settings_.sway_stalk_length_m},
      truth_writer_(node.create_writer<datethin_BunchTruth>()),
      frame_writer_(node.create_writer<datethin_CameraFrame>()),
      sonar_writer_(node.create_writer<datethin_SonarReading>()),
      outcome_writer_(node.create_writer<datethin_TaskOutcome>()),
      mix_engine_(bunch::mix_seed(settings_.seed ^ kMixSalt)) {
  node_.subscribe<datethin_TaskOutcome>([this](const auto& s) { on_outcome(*s.data); });
  node_.subscribe<datethin_TaskParameters>([this](const auto& s) { on_parameters(*s.data); });
  if (settings_.mount == CameraMount::arm) {
    node_.subscribe<datethin_ArmState>([this](const auto& s) { on_arm_state(*s.data); });
  }
  const std::string ledger_path =
      settings_.ended_file.empty()
          ? default_ended_file(node.participant().domain_id(), node.instance())
          : settings_.ended_file;
  ledger_.emplace(ledger_path, settings_.resume_since_wall_ns);
  if (settings_.resume_since_wall_ns) {
    for (const std::uint64_t id : ledger_->ended()) {
      if (id >= settings_.first_id &&
          id - settings_.first_id < static_cast<std::uint64_t>(settings_.count)) {
        arrived_.insert(id);
      }
    }
    node_.log().info("\"ended before restart\" file={} bunches={} malformed_lines={}",
                     runtime::quoted(ledger_path), arrived_.size(), ledger_->malformed_lines());
  }
  node_.every(kTickPeriod, [this] { tick(); });
  update_counters();
  node_.log().info(
      "\"generator ready\" count={} rate_hz={} combination={} seed={} first_id={} frame={}x{} "
      "clutter={} sway={} "
      "camera_rate_hz={} outcome_timeout_s={} camera={} wait_matched={}",
      settings_.count, settings_.rate_hz,
      settings_.whorl ? "w" + std::to_string(static_cast<int>(*settings_.whorl)) + "e" +
                            std::to_string(static_cast<int>(*settings_.epoch))
                      : std::string("mix"),
      settings_.seed, settings_.first_id, settings_.fixed_camera.width_px,
      settings_.fixed_camera.height_px, settings_.clutter, settings_.sway, settings_.camera_rate_hz,
      settings_.outcome_timeout_s, settings_.mount == CameraMount::arm ? "arm" : "fixed",
      settings_.wait_matched);
}

bool BunchGeneratorNode::ready_to_start() {
  if (settings_.wait_matched == 0) return true;
  // CameraFrame and SonarReading are volatile: a reader that matches later misses them. BunchTruth
  // is transient-local, but an arm that matches it only after its task ended cannot score that
  // task.
  if (frame_writer_.matched() >= settings_.wait_matched &&
      sonar_writer_.matched() >= settings_.wait_matched &&
      truth_writer_.matched() >= settings_.wait_matched) {
    return true;
  }
  if (elapsed_.elapsed_s() >= next_wait_log_at_s_) {
    node_.log().info(
        "\"waiting for readers\" CameraFrame={} SonarReading={} BunchTruth={} wanted={}",
        frame_writer_.matched(), sonar_writer_.matched(), truth_writer_.matched(),
        settings_.wait_matched);
    next_wait_log_at_s_ = elapsed_.elapsed_s() + kWaitLogPeriodS;
  }
  return false;
}

std::optional<Eigen::Isometry3d> BunchGeneratorNode::camera_pose_now() const {
  if (settings_.mount == CameraMount::fixed) return settings_.fixed_camera.base_T_camera;
  if (!base_T_tool_) return std::nullopt;
  const double age_s =
      static_cast<double>(runtime::monotonic_now_ns() - arm_state_received_monotonic_ns_) * 1e-9;
  if (age_s > settings_.arm_state_max_age_s) return std::nullopt;
  return bunch::arm_mounted_camera_pose(*base_T_tool_, settings_.tool_T_camera);
}

void BunchGeneratorNode::tick() {
  const double now_s = elapsed_.update(node_.clock().now_ns(), node_.clock().simulated());
  if (finished_) return;
  if (!started_) {
    if (!ready_to_start()) return;
    if (settings_.resume_since_wall_ns) {
      // A restart: wait for the transient-local history before deciding what is left to do.
      if (resume_settled_monotonic_ns_ == 0) {
        resume_settled_monotonic_ns_ = runtime::monotonic_now_ns() + kResumeSettleNs;
        node_.log().info("\"resuming batch\" since_wall_ns={} settle_ms={}",
                         *settings_.resume_since_wall_ns, kResumeSettleNs / 1'000'000);
      }
      if (runtime::monotonic_now_ns() < resume_settled_monotonic_ns_) return;
    }
    started_ = true;
    start_at_s_ = now_s;
    node_.log().info(
        "\"publishing\" readers_CameraFrame={} readers_SonarReading={} ended_before_restart={} "
        "in_flight_before_restart={}",
        frame_writer_.matched(), sonar_writer_.matched(), arrived_.size(),
        in_flight_before_.size());
  }

  const auto count = static_cast<std::size_t>(settings_.count);
  while (next_index_ < count) {
    if (offer_of(settings_.first_id + next_index_) != Offer::full) {
      publish_bunch(next_index_++);  // no frame, so no slot of the schedule
      continue;
    }
    if (now_s - start_at_s_ < static_cast<double>(slots_used_) / settings_.rate_hz) break;
    if (!camera_pose_now()) {
      // Arm camera without a fresh ArmState: hold the schedule and resume the rate from here.
      start_at_s_ = now_s - static_cast<double>(slots_used_) / settings_.rate_hz;
      if (now_s >= next_wait_log_at_s_) {
        node_.log().info("\"waiting for ArmState\" arm_id={} max_age_s={}",
                         settings_.arm_id.empty() ? "(any)" : settings_.arm_id,
                         settings_.arm_state_max_age_s);
        next_wait_log_at_s_ = now_s + kWaitLogPeriodS;
      }
      break;
    }
    publish_bunch(next_index_++);
    ++slots_used_;
  }

  if (settings_.sway) {
    const double frame_period_s = 1.0 / settings_.camera_rate_hz;
    for (auto& [id, live] : pending_) {
      if (live.timed_out || !live.bunch || now_s < live.next_frame_at_s) continue;
      const auto camera = camera_pose_now();
      if (!camera) break;
      publish_view(live, *live.bunch, *camera);
      live.next_frame_at_s += frame_period_s;
      if (live.next_frame_at_s < now_s)
        live.next_frame_at_s = now_s + frame_period_s;  // fell behind: skip
    }
  }
  if (!settings_.sway) reoffer_lost_frames();
  check_timeouts();
  update_counters();
  finish_if_done();
}

BunchGeneratorNode::Offer BunchGeneratorNode::offer_of(std::uint64_t id) const {
  if (!settings_.resume_since_wall_ns) return Offer::full;
  if (arrived_.contains(id)) return Offer::skip;
  return in_flight_before_.contains(id) ? Offer::truth_only : Offer::full;
}

void BunchGeneratorNode::on_parameters(const datethin_TaskParameters& p) {
  if (const auto it = pending_.find(p.task_id); it != pending_.end()) {
    it->second.reached_fusion = true;
    if (!settings_.sway) it->second.bunch.reset();  // no frame of it is needed again
  } else if (!started_ && settings_.resume_since_wall_ns &&
             p.header.wall_time_ns >= *settings_.resume_since_wall_ns &&
             p.task_id >= settings_.first_id &&
             p.task_id - settings_.first_id < static_cast<std::uint64_t>(settings_.count)) {
    in_flight_before_.insert(p.task_id);  // resume: sensor-fusion had it before the restart
  }
}

void BunchGeneratorNode::reoffer_lost_frames() {
  // CameraFrame and SonarReading are volatile: a sensor-fusion that was down (or restarted with
  // frames in its queue) never gets them again. A reader that matched after the last offer says
  // that may have happened; TaskParameters say it did not.
  const std::uint32_t frame_readers = readers_ever(frame_writer_.handle());
  const std::uint32_t sonar_readers = readers_ever(sonar_writer_.handle());
  const double now_s = elapsed_.elapsed_s();
  std::vector<std::uint64_t> exhausted;
  for (auto& [id, live] : pending_) {
    if (live.timed_out || live.reached_fusion ||
        now_s - live.offered_at_s < settings_.reoffer_after_s)
      continue;
    // Only when a frame and a sonar reader joined after the first offer (a restarted sensor-fusion
    // may have missed it): a slow one (a loaded machine, a sanitizer build) would otherwise get
    // the bunch twice, a second revision. Once offered again, the quiet period alone decides: a
    // re-offer sent just as the new reader matched can still be lost. A frame lost to a full
    // history under load is counted by sensor-fusion and left to the outcome timeout.
    const bool reader_joined =
        frame_readers > live.frame_readers_seen && sonar_readers > live.sonar_readers_seen;
    if (live.offers < 2 && !reader_joined) continue;
    if (live.offers > settings_.reoffer_max) {
      exhausted.push_back(id);
      continue;
    }
    const auto camera = camera_pose_now();
    if (!live.bunch || !camera) continue;
    publish_view(live, *live.bunch, *camera);
    node_.add_to_counter("bunches.reoffered");
    node_.log().info(
        "\"bunch offered again\" bunch_id={} offer={} reason=\"no TaskParameters within {:.1f} "
        "s{}\"",
        id, live.offers, settings_.reoffer_after_s,
        reader_joined ? " (a frame and a sonar reader joined since: sensor-fusion restarted?)"
                      : "");
  }
  for (const std::uint64_t id : exhausted) {
    fail_bunch(id, fmt::format(
                       "no TaskParameters after {} offers of the bunch's frame (lost on the way to "
                       "sensor-fusion, or it was down)",
                       settings_.reoffer_max + 1));
  }
}

void BunchGeneratorNode::fail_bunch(std::uint64_t id, const std::string& reason) {
  datethin_TaskOutcome o{};
  o.task_id = id;
  o.bunch_id = id;
  o.kind = datethin_TASK_THINNING;
  o.status = datethin_STATUS_FAILED;
  o.stage = datethin_STAGE_GENERATOR;
  o.fruits_left = -1;
  o.fruits_target = -1;
  dds::set_string(o.reason, reason);
  node_.error("bunch " + std::to_string(id) + " failed: " + reason);
  // Ended here: the sample that comes back to our own reader counts as a duplicate.
  if (node_.publish(outcome_writer_, o)) {
    mark_ended(id);
  } else {
    failed_.insert(id);
  }
  pending_.erase(id);
  dispose_truth(id);
}

void BunchGeneratorNode::publish_bunch(std::size_t index) {
  const std::uint64_t id = settings_.first_id + index;
  const std::uint64_t seed = bunch::bunch_seed(settings_.seed, index);
  // Drawn for every bunch, before anything can fail, so the combinations of later bunches never
  // depend on whether an earlier one was built.
  const auto [whorl, epoch] = settings_.whorl ? std::pair{*settings_.whorl, *settings_.epoch}
                                              : draw_combination(mix_engine_);
  const Offer offer = offer_of(id);
  if (offer == Offer::skip) {
    node_.add_to_counter("bunches.ended_before_restart");
    return;
  }
  try {
    bunch::Bunch built = bunch::generate_bunch(whorl, epoch, seed, settings_.rules);
    LiveBunch live;
    live.id = id;
    live.rest_base_T_bunch =
        bunch::default_bunch_pose(built, settings_.fixed_camera, settings_.bunch_distance_m);
    bunch::Engine sway_engine(bunch::mix_seed(seed ^ kSwaySalt));
    live.sway = make_sway(built, live.rest_base_T_bunch, sway_settings_, node_.clock().now_ns(),
                          sway_engine);
    live.sonar_noise = bunch::Engine(bunch::mix_seed(seed ^ kSonarSalt));
    TruthSample truth(id, built, live.rest_base_T_bunch, live.sway, settings_.fixed_camera);
    live.published_at_s = elapsed_.elapsed_s();
    // After a restart an outcome since the first start is this batch's (it may predate this offer).
    live.published_wall_ns = settings_.resume_since_wall_ns.value_or(runtime::wall_now_ns());
    // Truth first (transient-local: arm-sim has it before any task reaches it), then the sensors.
    if (!node_.publish(truth_writer_, truth.sample()))
      throw std::runtime_error("BunchTruth write failed");
    if (offer == Offer::full) {
      publish_view(live, built, *camera_pose_now());
    } else {
      live.reached_fusion = true;
      node_.add_to_counter("bunches.in_flight_before_restart");
    }
    node_.log().info(
        "\"bunch published\" bunch_id={} seed={} whorl={} epoch={} fruitlet_load={} "
        "remaining_length_cm={:.2f} "
        "target_fruits_left={} spikelets={}",
        id, seed, static_cast<int>(whorl), static_cast<int>(epoch), truth.sample().fruitlet_load,
        truth.sample().remaining_length_cm, truth.sample().target_fruits_left,
        built.spikelets.size());
    if (settings_.sway) live.next_frame_at_s = live.published_at_s + 1.0 / settings_.camera_rate_hz;
    // Kept for the frames to come: a swaying bunch's, or a re-offer until sensor-fusion has it.
    if (settings_.sway || !live.reached_fusion) live.bunch = std::move(built);
    pending_.emplace(id, std::move(live));
    node_.add_to_counter("bunches.published");
  } catch (const std::exception& e) {
    failed_.insert(id);
    node_.error("bunch " + std::to_string(id) + " not published: " + e.what());
  }
}

void BunchGeneratorNode::publish_view(LiveBunch& live, const bunch::Bunch& built,
                                      const Eigen::Isometry3d& base_T_camera) {
  // One capture instant for the pose, the image and the sonar; the header is stamped after the
  // render, later by the render time (a few ms at 640x480).
  const std::int64_t capture_ns = node_.clock().now_ns();
  const Eigen::Isometry3d base_T_bunch = live.sway.pose_at(live.rest_base_T_bunch, capture_ns);
  bunch::PinholeCamera camera = settings_.fixed_camera;
  camera.base_T_camera = base_T_camera;
  bunch::RenderOptions options;
  options.clutter = settings_.clutter;
  options.clutter_seed = bunch::mix_seed(built.seed ^ kClutterSalt);
  renderer_.render(built, base_T_bunch, camera, options, image_);
  const std::uint64_t sequence = ++frame_sequence_;
  ++live.offers;
  live.offered_at_s = elapsed_.elapsed_s();
  live.frame_readers_seen = readers_ever(frame_writer_.handle());
  live.sonar_readers_seen = readers_ever(sonar_writer_.handle());

  bunch::SonarConfig sonar;
  sonar.base_T_sonar = base_T_camera;  // beside the camera, same axes (DESIGN 4.2)
  sonar.load_relative_error = settings_.sonar_load_error_fraction;
  sonar.range_error_m = settings_.sonar_range_error_m;
  const bunch::SonarReading measured =
      bunch::read_sonar(built, base_T_bunch, sonar, live.sonar_noise);

  // Sonar before the frame: a fusion stage that pairs them finds the reading already there.
  datethin_SonarReading reading{};
  fill_sonar_reading(reading, measured, base_T_camera, sonar.load_relative_error, live.id, sequence,
                     labels_);
  node_.publish(sonar_writer_, reading);
  datethin_CameraFrame frame{};
  fill_camera_frame(frame, image_, camera, live.id, sequence, built, labels_);
  if (node_.publish(frame_writer_, frame)) node_.add_to_counter("frames.published");
}

void BunchGeneratorNode::on_outcome(const datethin_TaskOutcome& outcome) {
  if (const auto refused = check_task_outcome(outcome)) {
    node_.reject("TaskOutcome", *refused);
    return;
  }
  const std::uint64_t id = outcome.task_id;
  if (outcome.kind != datethin_TASK_THINNING) {
    node_.add_to_counter("outcomes.other_tasks");  // a throw shares the id space, not our bunches
    return;
  }
  if (arrived_.contains(id)) {
    node_.add_to_counter("outcomes.duplicate");
    return;
  }
  if (settings_.resume_since_wall_ns && !started_ && id >= settings_.first_id &&
      id - settings_.first_id < static_cast<std::uint64_t>(settings_.count) &&
      outcome.header.wall_time_ns >= *settings_.resume_since_wall_ns) {
    // Resume: this batch's bunch ended before the restart; it is not published again.
    mark_ended(id);
    in_flight_before_.erase(id);
    node_.log().info("\"outcome before restart\" bunch_id={} status={} stage={}", id,
                     dds::enum_name(outcome.status), dds::enum_name(outcome.stage));
    return;
  }
  const auto it = pending_.find(id);
  if (it == pending_.end()) {
    // Not one of ours, or ours but not published yet (a previous run's outcome kept by a
    // transient-local writer): neither ends a bunch of this run.
    node_.add_to_counter("outcomes.other_tasks");
    node_.log().debug("\"outcome ignored\" task_id={} reason=\"no pending bunch with this id\"",
                      id);
    return;
  }
  if (outcome.header.wall_time_ns != 0 &&
      outcome.header.wall_time_ns < it->second.published_wall_ns) {
    node_.add_to_counter("outcomes.stale");
    node_.log().info(
        "\"outcome ignored\" task_id={} reason=\"older than the bunch (a previous run's)\"", id);
    return;
  }
  node_.log().info("\"outcome\" bunch_id={} status={} stage={} reason={} after_timeout={}", id,
                   dds::enum_name(outcome.status), dds::enum_name(outcome.stage),
                   runtime::quoted(std::string(dds::get_string(outcome.reason))),
                   it->second.timed_out);
  pending_.erase(it);
  mark_ended(id);
  dispose_truth(id);
  update_counters();
  finish_if_done();
}

void BunchGeneratorNode::on_arm_state(const datethin_ArmState& state) {
  if (!settings_.arm_id.empty() && dds::get_string(state.arm_id) != settings_.arm_id) return;
  if (const auto refused = check_arm_state(state)) {
    node_.reject("ArmState", *refused);
    return;
  }
  base_T_tool_ = from_pose(state.tool_pose);
  arm_state_received_monotonic_ns_ = runtime::monotonic_now_ns();
}

void BunchGeneratorNode::mark_ended(std::uint64_t bunch_id) {
  arrived_.insert(bunch_id);
  try {
    ledger_->record(bunch_id, runtime::wall_now_ns());
  } catch (const std::exception& e) {
    // The batch goes on; only a restart would publish this bunch again.
    node_.error(e.what());
  }
}

void BunchGeneratorNode::dispose_truth(std::uint64_t bunch_id) {
  // Dispose tells readers the bunch is done; unregister frees the instances (bounded memory).
  node_.retire(truth_writer_, bunch_id, dds::QosLimits::kRetireGrace,
               dds::ServiceNode::Retire::dispose_and_unregister);
}

void BunchGeneratorNode::check_timeouts() {
  const double now_s = elapsed_.elapsed_s();
  for (auto& [id, live] : pending_) {
    if (live.timed_out || now_s - live.published_at_s < settings_.outcome_timeout_s) continue;
    live.timed_out = true;
    live.bunch.reset();  // no more frames for it; its truth stays until we exit
    node_.add_to_counter("outcomes.timed_out");
    node_.log().warn("\"outcome timed out\" bunch_id={} waited_s={:.1f}", id,
                     now_s - live.published_at_s);
    node_.set_state(datethin_SERVICE_DEGRADED);
  }
}

void BunchGeneratorNode::finish_if_done() {
  if (finished_ || next_index_ < static_cast<std::size_t>(settings_.count)) return;
  if (!std::all_of(pending_.begin(), pending_.end(),
                   [](const auto& p) { return p.second.timed_out; }))
    return;
  finished_ = true;
  std::vector<std::uint64_t> missing;
  for (const auto& [id, live] : pending_) missing.push_back(id);
  if (!failed_.empty()) {
    node_.log().error("\"bunches not published\" failed_ids={}",
                      join_ids(std::vector<std::uint64_t>(failed_.begin(), failed_.end())));
  }
  if (missing.empty()) {
    node_.log().info("\"all outcomes arrived\" bunches={}", arrived_.size());
  } else {
    node_.error(fmt::format("outcomes missing after {} s for bunch ids {}",
                            settings_.outcome_timeout_s, join_ids(missing)));
    node_.log().warn("\"outcomes missing\" missing_ids={} arrived={}", join_ids(missing),
                     arrived_.size());
  }
  node_.stop();
}

void BunchGeneratorNode::update_counters() {
  node_.set_counter("bunches.pending", pending_.size());
  node_.set_counter("outcomes.arrived", arrived_.size());
  node_.set_counter("bunches.failed", failed_.size());
}

int BunchGeneratorNode::exit_code() const {
  if (!finished_) return runtime::kExitOk;  // stopped by a signal: a clean stop
  if (!failed_.empty()) return runtime::kExitFailure;
  return pending_.empty() ? runtime::kExitOk : kExitOutcomesMissing;
}

void BunchGeneratorNode::log_pending_on_stop() const {
  if (finished_) return;
  std::vector<std::uint64_t> ids;
  for (const auto& [id, live] : pending_) ids.push_back(id);
  node_.log().info("\"stopped before every outcome arrived\" pending_ids={} published={} of={}",
                   join_ids(ids), next_index_, settings_.count);
}

}  // namespace datethin::generator
