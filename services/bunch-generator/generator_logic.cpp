#include "generator_logic.hpp"

#include "samples.hpp"

#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/dataset.hpp"
#include "datethin/dds/checks.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/dds/task_outcome.hpp"
#include "datethin/runtime/log.hpp"
#include "datethin/runtime/options.hpp"

#include <fmt/format.h>
#include <algorithm>

namespace datethin::generator {
namespace {

constexpr std::uint64_t kMixSalt = 0x4D49582D434F4D42ULL;  // the run's combination draws
constexpr double kWaitLogPeriodS = 5.0;
// After a restart, wall time for the transient-local history (TaskOutcome, TaskParameters) to
// arrive from the matched writers before the batch resumes.
constexpr std::int64_t kResumeSettleNs = 1'500'000'000;

std::string join_ids(const std::vector<std::uint64_t>& ids) {
  std::string out;
  for (const auto id : ids) out += (out.empty() ? "" : ",") + std::to_string(id);
  return out.empty() ? "none" : out;
}

LogLine info(std::string text) {
  return {LogLine::Level::info, std::move(text)};
}

}  // namespace

std::pair<bunch::Whorl, bunch::Epoch> draw_combination(bunch::Engine& mix_engine) {
  const int index = std::min(8, static_cast<int>(bunch::uniform01(mix_engine) * 9.0));
  return {static_cast<bunch::Whorl>(index / 3 + 1), static_cast<bunch::Epoch>(index % 3 + 1)};
}

bunch::Engine batch_mix_engine(std::uint64_t run_seed) {
  return bunch::Engine(bunch::mix_seed(run_seed ^ kMixSalt));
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

GeneratorLogic::GeneratorLogic(GeneratorSettings settings, bunch::Engine mix_engine,
                               const std::set<std::uint64_t>& ended_before_restart)
    : settings_(std::move(settings)), mix_engine_(mix_engine) {
  if (!settings_.resume_since_wall_ns) return;
  for (const std::uint64_t id : ended_before_restart) {
    if (in_batch(id)) arrived_.insert(id);
  }
}

bool GeneratorLogic::in_batch(std::uint64_t id) const {
  return id >= settings_.first_id &&
         id - settings_.first_id < static_cast<std::uint64_t>(settings_.count);
}

bool GeneratorLogic::ready_to_start(const Instant& now, const Readers& readers,
                                    GeneratorEvents& events) {
  if (settings_.wait_matched == 0) return true;
  // CameraFrame and SonarReading are volatile: a reader that matches later misses them. BunchTruth
  // is transient-local, but an arm that matches it only after its task ended cannot score that
  // task.
  const ReaderCounts& m = readers.matched;
  if (m.frame >= settings_.wait_matched && m.sonar >= settings_.wait_matched &&
      m.truth >= settings_.wait_matched) {
    return true;
  }
  if (now.elapsed_s >= next_wait_log_at_s_) {
    events.emplace_back(info(fmt::format(
        "\"waiting for readers\" CameraFrame={} SonarReading={} BunchTruth={} wanted={}", m.frame,
        m.sonar, m.truth, settings_.wait_matched)));
    next_wait_log_at_s_ = now.elapsed_s + kWaitLogPeriodS;
  }
  return false;
}

bool GeneratorLogic::start(const Instant& now, const Readers& readers, GeneratorEvents& events) {
  if (!ready_to_start(now, readers, events)) return false;
  if (settings_.resume_since_wall_ns) {
    // A restart: wait for the transient-local history before deciding what is left to do.
    if (resume_settled_monotonic_ns_ == 0) {
      resume_settled_monotonic_ns_ = now.monotonic_ns + kResumeSettleNs;
      events.emplace_back(
          info(fmt::format("\"resuming batch\" since_wall_ns={} settle_ms={}",
                           *settings_.resume_since_wall_ns, kResumeSettleNs / 1'000'000)));
    }
    if (now.monotonic_ns < resume_settled_monotonic_ns_) return false;
  }
  started_ = true;
  start_at_s_ = now.elapsed_s;
  events.emplace_back(info(fmt::format(
      "\"publishing\" readers_CameraFrame={} readers_SonarReading={} ended_before_restart={} "
      "in_flight_before_restart={}",
      readers.matched.frame, readers.matched.sonar, arrived_.size(), in_flight_before_.size())));
  return true;
}

GeneratorEvents GeneratorLogic::tick(const Instant& now, const Readers& readers) {
  GeneratorEvents events;
  now_s_ = now.elapsed_s;
  if (finished_) return events;
  if (!started_ && !start(now, readers, events)) return events;
  schedule(now, readers, events);
  if (settings_.sway) {
    sway_frames(now, readers, events);
  } else {
    reoffer_lost_frames(now, readers, events);
  }
  check_timeouts(now, events);
  return events;
}

GeneratorEvents GeneratorLogic::end_tick() {
  GeneratorEvents events;
  if (finished_ || !started_) return events;
  events = counters();
  finish_if_done(events);
  return events;
}

std::optional<Eigen::Isometry3d> GeneratorLogic::camera_pose(std::int64_t monotonic_ns) const {
  if (settings_.mount == CameraMount::fixed) return settings_.fixed_camera.base_T_camera;
  if (!base_T_tool_) return std::nullopt;
  const double age_s = static_cast<double>(monotonic_ns - arm_state_received_monotonic_ns_) * 1e-9;
  if (age_s > settings_.arm_state_max_age_s) return std::nullopt;
  return bunch::arm_mounted_camera_pose(*base_T_tool_, settings_.tool_T_camera);
}

void GeneratorLogic::schedule(const Instant& now, const Readers& readers, GeneratorEvents& events) {
  const auto count = static_cast<std::size_t>(settings_.count);
  const double now_s = now.elapsed_s;
  for (std::size_t framed = 0; next_index_ < count && framed < kMaxFramesPerTick;) {
    if (offer_of(settings_.first_id + next_index_) != Offer::full) {
      offer_bunch(next_index_++, now, readers, events);  // no frame, so no slot of the schedule
      continue;
    }
    if (now_s - start_at_s_ < static_cast<double>(slots_used_) / settings_.rate_hz) break;
    if (!camera_pose(now.monotonic_ns)) {
      // Arm camera without a fresh ArmState: hold the schedule and resume the rate from here.
      start_at_s_ = now_s - static_cast<double>(slots_used_) / settings_.rate_hz;
      if (now_s >= next_wait_log_at_s_) {
        events.emplace_back(info(fmt::format("\"waiting for ArmState\" arm_id={} max_age_s={}",
                                             settings_.arm_id.empty() ? "(any)" : settings_.arm_id,
                                             settings_.arm_state_max_age_s)));
        next_wait_log_at_s_ = now_s + kWaitLogPeriodS;
      }
      break;
    }
    offer_bunch(next_index_++, now, readers, events);
    ++slots_used_;
    ++framed;
  }
}

GeneratorLogic::Offer GeneratorLogic::offer_of(std::uint64_t id) const {
  if (!settings_.resume_since_wall_ns) return Offer::full;
  if (arrived_.contains(id)) return Offer::skip;
  return in_flight_before_.contains(id) ? Offer::truth_only : Offer::full;
}

void GeneratorLogic::offer_bunch(std::size_t index, const Instant& now, const Readers& readers,
                                 GeneratorEvents& events) {
  const std::uint64_t id = settings_.first_id + index;
  // Drawn for every bunch, before anything can fail, so the combinations of later bunches never
  // depend on whether an earlier one was built.
  const auto [whorl, epoch] = settings_.whorl ? std::pair{*settings_.whorl, *settings_.epoch}
                                              : draw_combination(mix_engine_);
  const Offer offer = offer_of(id);
  if (offer == Offer::skip) {
    events.emplace_back(CounterAdd{"bunches.ended_before_restart"});
    return;
  }
  BunchOffer out;
  out.index = index;
  out.bunch_id = id;
  out.seed = bunch::bunch_seed(settings_.seed, index);
  out.whorl = whorl;
  out.epoch = epoch;
  LiveBunch live;
  live.published_at_s = now.elapsed_s;
  // After a restart an outcome since the first start is this batch's (it may predate this offer).
  live.published_wall_ns = settings_.resume_since_wall_ns.value_or(now.wall_ns);
  if (offer == Offer::full) {
    out.base_T_camera = camera_pose(now.monotonic_ns);
    ++live.offers;
    live.offered_at_s = now.elapsed_s;
    live.readers_seen = readers.ever;
  } else {
    live.reached_fusion = true;
    out.counters.emplace_back("bunches.in_flight_before_restart");
  }
  out.counters.emplace_back("bunches.published");
  if (settings_.sway) live.next_frame_at_s = live.published_at_s + 1.0 / settings_.camera_rate_hz;
  // Kept for the frames to come: a swaying bunch's, or a re-offer until sensor-fusion has it.
  live.frames_kept = settings_.sway || !live.reached_fusion;
  out.keep_for_frames = live.frames_kept;
  pending_.emplace(id, live);
  events.emplace_back(std::move(out));
}

void GeneratorLogic::offer_frame(std::uint64_t id, LiveBunch& live,
                                 const Eigen::Isometry3d& base_T_camera, const Readers& readers,
                                 GeneratorEvents& events) {
  ++live.offers;
  live.offered_at_s = now_s_;
  live.readers_seen = readers.ever;
  events.emplace_back(FrameOffer{id, base_T_camera});
}

void GeneratorLogic::on_frame_written(std::uint64_t bunch_id, const ReaderCounts& readers_ever) {
  if (const auto it = pending_.find(bunch_id); it != pending_.end()) {
    it->second.readers_seen = readers_ever;
  }
}

GeneratorEvents GeneratorLogic::on_bunch_not_published(std::uint64_t bunch_id,
                                                       const std::string& what) {
  pending_.erase(bunch_id);
  failed_.insert(bunch_id);
  return {FramesDone{bunch_id},
          ErrorReport{"bunch " + std::to_string(bunch_id) + " not published: " + what}};
}

void GeneratorLogic::sway_frames(const Instant& now, const Readers& readers,
                                 GeneratorEvents& events) {
  const double now_s = now.elapsed_s;
  const double frame_period_s = 1.0 / settings_.camera_rate_hz;
  for (auto& [id, live] : pending_) {
    if (live.timed_out || !live.frames_kept || now_s < live.next_frame_at_s) continue;
    const auto camera = camera_pose(now.monotonic_ns);
    if (!camera) break;
    offer_frame(id, live, *camera, readers, events);
    live.next_frame_at_s += frame_period_s;
    if (live.next_frame_at_s < now_s) live.next_frame_at_s = now_s + frame_period_s;  // fell behind
  }
}

GeneratorEvents GeneratorLogic::on_parameters(const datethin_TaskParameters& p) {
  GeneratorEvents events;
  if (const auto it = pending_.find(p.task_id); it != pending_.end()) {
    it->second.reached_fusion = true;
    if (!settings_.sway && it->second.frames_kept) {
      it->second.frames_kept = false;  // no frame of it is needed again
      events.emplace_back(FramesDone{p.task_id});
    }
  } else if (!started_ && settings_.resume_since_wall_ns &&
             p.header.wall_time_ns >= *settings_.resume_since_wall_ns && in_batch(p.task_id)) {
    in_flight_before_.insert(p.task_id);  // resume: sensor-fusion had it before the restart
  }
  return events;
}

void GeneratorLogic::reoffer_lost_frames(const Instant& now, const Readers& readers,
                                         GeneratorEvents& events) {
  // CameraFrame and SonarReading are volatile: a sensor-fusion that was down (or restarted with
  // frames in its queue) never gets them again. A reader that matched after the last offer says
  // that may have happened; TaskParameters say it did not.
  const double now_s = now.elapsed_s;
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
    const bool reader_joined = readers.ever.frame > live.readers_seen.frame &&
                               readers.ever.sonar > live.readers_seen.sonar;
    if (live.offers < 2 && !reader_joined) continue;
    if (live.offers > settings_.reoffer_max) {
      exhausted.push_back(id);
      continue;
    }
    const auto camera = camera_pose(now.monotonic_ns);
    if (!live.frames_kept || !camera) continue;
    offer_frame(id, live, *camera, readers, events);
    events.emplace_back(CounterAdd{"bunches.reoffered"});
    events.emplace_back(info(fmt::format(
        "\"bunch offered again\" bunch_id={} offer={} reason=\"no TaskParameters within {:.1f} "
        "s{}\"",
        id, live.offers, settings_.reoffer_after_s,
        reader_joined ? " (a frame and a sonar reader joined since: sensor-fusion restarted?)"
                      : "")));
  }
  for (const std::uint64_t id : exhausted) {
    fail_bunch(id,
               fmt::format("no TaskParameters after {} offers of the bunch's frame (lost on the "
                           "way to sensor-fusion, or it was down)",
                           settings_.reoffer_max + 1),
               events);
  }
}

void GeneratorLogic::fail_bunch(std::uint64_t id, const std::string& reason,
                                GeneratorEvents& events) {
  datethin_TaskOutcome o = dds::task_outcome({.task_id = id,
                                              .kind = datethin_TASK_THINNING,
                                              .status = datethin_STATUS_FAILED,
                                              .stage = datethin_STAGE_GENERATOR,
                                              .reason = reason,
                                              .bunch_id = id});
  o.fruits_left = -1;
  o.fruits_target = -1;
  events.emplace_back(ErrorReport{"bunch " + std::to_string(id) + " failed: " + reason});
  // Ended here (on_failure_written): the sample that comes back to our own reader counts as a
  // duplicate.
  events.emplace_back(BunchFailure{o});
  pending_.erase(id);
  events.emplace_back(FramesDone{id});
  events.emplace_back(TruthDisposal{id});
}

GeneratorEvents GeneratorLogic::on_failure_written(std::uint64_t bunch_id, bool written) {
  GeneratorEvents events;
  if (written) {
    arrived_.insert(bunch_id);
    events.emplace_back(EndedBunch{bunch_id});
  } else {
    failed_.insert(bunch_id);
  }
  return events;
}

std::optional<GeneratorEvents> GeneratorLogic::verdict_before_pending(
    const datethin_TaskOutcome& outcome) {
  if (const auto refused = check_task_outcome(outcome)) {
    return GeneratorEvents{dds::InputRefusal{"TaskOutcome", *refused}};
  }
  const std::uint64_t id = outcome.task_id;
  if (outcome.kind != datethin_TASK_THINNING) {
    // A throw shares the id space, not our bunches.
    return GeneratorEvents{CounterAdd{"outcomes.other_tasks"}};
  }
  if (arrived_.contains(id)) return GeneratorEvents{CounterAdd{"outcomes.duplicate"}};
  if (settings_.resume_since_wall_ns && !started_ && in_batch(id) &&
      outcome.header.wall_time_ns >= *settings_.resume_since_wall_ns) {
    // Resume: this batch's bunch ended before the restart; it is not published again.
    arrived_.insert(id);
    in_flight_before_.erase(id);
    return GeneratorEvents{
        EndedBunch{id},
        info(fmt::format("\"outcome before restart\" bunch_id={} status={} stage={}", id,
                         dds::enum_name(outcome.status), dds::enum_name(outcome.stage)))};
  }
  if (!pending_.contains(id)) {
    // Not one of ours, or ours but not published yet (a previous run's outcome kept by a
    // transient-local writer): neither ends a bunch of this run.
    return GeneratorEvents{
        CounterAdd{"outcomes.other_tasks"},
        LogLine{LogLine::Level::debug,
                fmt::format("\"outcome ignored\" task_id={} reason=\"no pending bunch with this "
                            "id\"",
                            id)}};
  }
  return std::nullopt;
}

GeneratorEvents GeneratorLogic::on_outcome(const datethin_TaskOutcome& outcome) {
  if (auto verdict = verdict_before_pending(outcome)) return std::move(*verdict);
  const std::uint64_t id = outcome.task_id;
  const auto it = pending_.find(id);
  if (outcome.header.wall_time_ns != 0 &&
      outcome.header.wall_time_ns < it->second.published_wall_ns) {
    return {CounterAdd{"outcomes.stale"},
            info(fmt::format(
                "\"outcome ignored\" task_id={} reason=\"older than the bunch (a previous run's)\"",
                id))};
  }
  GeneratorEvents events;
  events.emplace_back(info(fmt::format(
      "\"outcome\" bunch_id={} status={} stage={} reason={} after_timeout={}", id,
      dds::enum_name(outcome.status), dds::enum_name(outcome.stage),
      runtime::quoted(std::string(dds::get_string(outcome.reason))), it->second.timed_out)));
  pending_.erase(it);
  arrived_.insert(id);
  events.emplace_back(EndedBunch{id});
  events.emplace_back(FramesDone{id});
  events.emplace_back(TruthDisposal{id});
  const GeneratorEvents now = counters();
  events.insert(events.end(), now.begin(), now.end());
  finish_if_done(events);
  return events;
}

GeneratorEvents GeneratorLogic::on_arm_state(const datethin_ArmState& state,
                                             std::int64_t monotonic_ns) {
  if (!settings_.arm_id.empty() && dds::get_string(state.arm_id) != settings_.arm_id) return {};
  if (const auto refused = check_arm_state(state)) return {dds::InputRefusal{"ArmState", *refused}};
  base_T_tool_ = from_pose(state.tool_pose);
  arm_state_received_monotonic_ns_ = monotonic_ns;
  return {};
}

void GeneratorLogic::check_timeouts(const Instant& now, GeneratorEvents& events) {
  const double now_s = now.elapsed_s;
  for (auto& [id, live] : pending_) {
    if (live.timed_out || now_s - live.published_at_s < settings_.outcome_timeout_s) continue;
    live.timed_out = true;
    if (live.frames_kept) {
      live.frames_kept = false;  // no more frames for it; its truth stays until we exit
      events.emplace_back(FramesDone{id});
    }
    events.emplace_back(CounterAdd{"outcomes.timed_out"});
    events.emplace_back(LogLine{LogLine::Level::warn,
                                fmt::format("\"outcome timed out\" bunch_id={} waited_s={:.1f}", id,
                                            now_s - live.published_at_s)});
    events.emplace_back(StateChange{datethin_SERVICE_DEGRADED});
  }
}

void GeneratorLogic::finish_if_done(GeneratorEvents& events) {
  if (finished_ || next_index_ < static_cast<std::size_t>(settings_.count)) return;
  if (!std::all_of(pending_.begin(), pending_.end(),
                   [](const auto& p) { return p.second.timed_out; }))
    return;
  finished_ = true;
  std::vector<std::uint64_t> missing;
  for (const auto& [id, live] : pending_) missing.push_back(id);
  if (!failed_.empty()) {
    events.emplace_back(
        LogLine{LogLine::Level::error,
                fmt::format("\"bunches not published\" failed_ids={}",
                            join_ids(std::vector<std::uint64_t>(failed_.begin(), failed_.end())))});
  }
  if (missing.empty()) {
    events.emplace_back(info(fmt::format("\"all outcomes arrived\" bunches={}", arrived_.size())));
  } else {
    events.emplace_back(ErrorReport{fmt::format("outcomes missing after {} s for bunch ids {}",
                                                settings_.outcome_timeout_s, join_ids(missing))});
    events.emplace_back(
        LogLine{LogLine::Level::warn, fmt::format("\"outcomes missing\" missing_ids={} arrived={}",
                                                  join_ids(missing), arrived_.size())});
  }
  events.emplace_back(Stop{});
}

GeneratorEvents GeneratorLogic::counters() const {
  return {CounterSet{"bunches.pending", pending_.size()},
          CounterSet{"outcomes.arrived", arrived_.size()},
          CounterSet{"bunches.failed", failed_.size()}};
}

int GeneratorLogic::exit_code() const {
  if (!finished_) return runtime::kExitOk;  // stopped by a signal: a clean stop
  if (!failed_.empty()) return runtime::kExitFailure;
  return pending_.empty() ? runtime::kExitOk : kExitOutcomesMissing;
}

std::optional<LogLine> GeneratorLogic::pending_on_stop() const {
  if (finished_) return std::nullopt;
  std::vector<std::uint64_t> ids;
  for (const auto& [id, live] : pending_) ids.push_back(id);
  return info(
      fmt::format("\"stopped before every outcome arrived\" pending_ids={} published={} "
                  "of={}",
                  join_ids(ids), next_index_, settings_.count));
}

}  // namespace datethin::generator
