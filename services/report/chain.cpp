#include "chain.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "datethin/runtime/quantile.hpp"

namespace datethin::report {

Distribution distribution(const std::vector<double>& values) {
  Distribution d;
  if (values.empty()) return d;
  d.count = values.size();
  d.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  d.min = *lo;
  d.max = *hi;
  d.p50 = runtime::quantile(values, 0.5);
  d.p99 = runtime::quantile(values, 0.99);
  return d;
}

nlohmann::json Distribution::to_json() const {
  return {{"count", count}, {"mean", mean}, {"min", min}, {"p50", p50}, {"p99", p99}, {"max", max}};
}

double mean_scaled_absolute_error(std::span<const double> truth, std::span<const double> estimate) {
  if (truth.size() != estimate.size())
    throw std::invalid_argument("MSAE: truth and estimate differ in size");
  if (truth.empty()) throw std::invalid_argument("MSAE of an empty set");
  double sum = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == 0.0) throw std::domain_error("MSAE: a true value is zero");
    sum += std::abs(truth[i] - estimate[i]) / std::abs(truth[i]);
  }
  return sum / static_cast<double>(truth.size());
}

std::string reason_pattern(std::string_view reason) {
  std::string out;
  for (std::size_t i = 0; i < reason.size();) {
    if (std::isdigit(static_cast<unsigned char>(reason[i])) != 0) {
      while (i < reason.size() &&
             (std::isdigit(static_cast<unsigned char>(reason[i])) != 0 ||
              (reason[i] == '.' && i + 1 < reason.size() &&
               std::isdigit(static_cast<unsigned char>(reason[i + 1])) != 0))) {
        ++i;
      }
      out += '#';
    } else {
      out += reason[i++];
    }
  }
  return out;
}

void ChainBook::add_frame(FrameRecord r) {
  FrameKey key{r.camera_id, r.frame_sequence};
  frames_.emplace(std::move(key), std::move(r));
}
void ChainBook::add_parameters(ParametersRecord r) {
  parameters_.emplace(TaskKey{r.task_id, r.revision}, std::move(r));
}
void ChainBook::add_meta(StageRecord r) {
  meta_.emplace(TaskKey{r.task_id, r.revision}, r);
}
void ChainBook::add_trajectory(StageRecord r) {
  trajectories_.emplace(TaskKey{r.task_id, r.revision}, r);
}
void ChainBook::add_outcome(OutcomeRecord r) {
  outcomes_.push_back(std::move(r));
}
void ChainBook::add_truth(TruthRecord r) {
  truths_.emplace(r.bunch_id, r);
}

namespace {

double ms_between(const Stamp& from, const Stamp& to) {
  return static_cast<double>(to.wall_ns - from.wall_ns) * 1e-6;
}

// The stage record of the revision an outcome ended: the outcome's own, else the task's newest.
const StageRecord* revision_run(
    const std::map<std::pair<std::uint64_t, std::uint32_t>, StageRecord>& records,
    const OutcomeRecord& o) {
  if (const auto it = records.find({o.task_id, o.revision}); it != records.end())
    return &it->second;
  const auto it = records.upper_bound({o.task_id, std::numeric_limits<std::uint32_t>::max()});
  if (it != records.begin() && std::prev(it)->first.first == o.task_id)
    return &std::prev(it)->second;
  return nullptr;
}

}  // namespace

namespace {

using TaskKey = std::pair<std::uint64_t, std::uint32_t>;
using FrameMap = std::map<std::pair<std::string, std::uint64_t>, FrameRecord>;
using ParametersMap = std::map<TaskKey, ParametersRecord>;
using StageMap = std::map<TaskKey, StageRecord>;
using TruthMap = std::map<std::uint64_t, TruthRecord>;
// Outcomes per task id, by wall time: the first decides how the task ended.
using OutcomesByTask = std::map<std::uint64_t, std::vector<const OutcomeRecord*>>;

OutcomesByTask outcomes_by_task(const std::vector<OutcomeRecord>& outcomes, ChainSummary& s) {
  OutcomesByTask by_task;
  for (const auto& o : outcomes) by_task[o.task_id].push_back(&o);
  for (auto& [id, list] : by_task) {
    std::sort(list.begin(), list.end(),
              [](const auto* a, const auto* b) { return a->stamp.wall_ns < b->stamp.wall_ns; });
    if (list.size() > 1) {
      ++s.duplicates;
      s.duplicate_ids.push_back(id);
    }
  }
  return by_task;
}

void count_bunches(const TruthMap& truths, const OutcomesByTask& by_task, ChainSummary& s) {
  std::set<std::uint64_t> ids;
  for (const auto& [id, t] : truths) ids.insert(id);
  if (ids.empty()) {
    for (const auto& [id, list] : by_task) ids.insert(id);
  }
  s.bunches = ids.size();
  for (const auto id : ids) {
    if (!by_task.contains(id)) {
      ++s.missing;
      s.missing_ids.push_back(id);
    }
  }
}

void group_rejections(const OutcomesByTask& by_task, ChainSummary& s) {
  std::map<std::tuple<std::string, std::string, std::string>, RejectionGroup> groups;
  for (const auto& [id, list] : by_task) {
    const OutcomeRecord& o = *list.front();
    if (o.done) {
      ++s.completed;
      continue;
    }
    ++s.not_completed;
    auto& g = groups[{o.status, o.stage, reason_pattern(o.reason)}];
    if (g.count == 0) {
      g.status = o.status;
      g.stage = o.stage;
      g.pattern = reason_pattern(o.reason);
      g.example = o.reason;
    }
    ++g.count;
  }
  for (auto& [key, g] : groups) s.rejections.push_back(g);
  std::stable_sort(s.rejections.begin(), s.rejections.end(),
                   [](const auto& a, const auto& b) { return a.count > b.count; });
}

struct PlanningLatency {
  LatencyRow fusion{"fusion: CameraFrame -> TaskParameters", {}, {}};
  LatencyRow mapper{"mapper: TaskParameters -> MetaParameters", {}, {}};
  LatencyRow planner{"planner: MetaParameters -> Trajectory", {}, {}};
  LatencyRow to_plan{"frame to plan: CameraFrame -> Trajectory", {}, {}};
};

// Matched by (task id, revision) and the frame's (camera id, sequence); counts re-plans.
PlanningLatency planning_latency(const FrameMap& frames, const ParametersMap& parameters,
                                 const StageMap& meta, const StageMap& trajectories,
                                 ChainSummary& s) {
  PlanningLatency l;
  const auto frame_of = [&](const ParametersRecord& p) -> const FrameRecord* {
    const auto it = frames.find({p.camera_id, p.frame_sequence});
    return it == frames.end() ? nullptr : &it->second;
  };
  for (const auto& [key, p] : parameters) {
    if (const auto* f = frame_of(p)) l.fusion.samples_ms.push_back(ms_between(f->stamp, p.stamp));
  }
  for (const auto& [key, m] : meta) {
    if (const auto it = parameters.find(key); it != parameters.end()) {
      l.mapper.samples_ms.push_back(ms_between(it->second.stamp, m.stamp));
    }
  }
  for (const auto& [key, t] : trajectories) {
    if (t.replanned) ++s.replanned;
    if (const auto it = meta.find(key); it != meta.end())
      l.planner.samples_ms.push_back(ms_between(it->second.stamp, t.stamp));
    if (const auto it = parameters.find(key); it != parameters.end()) {
      if (const auto* f = frame_of(it->second))
        l.to_plan.samples_ms.push_back(ms_between(f->stamp, t.stamp));
    }
  }
  return l;
}

/// The earliest frame stamp of the run; per bunch id, the earliest frame of that bunch.
Stamp first_frames(const FrameMap& frames, std::map<std::uint64_t, Stamp>& first_frame) {
  Stamp first{std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::max()};
  for (const auto& [key, f] : frames) {
    first.wall_ns = std::min(first.wall_ns, f.stamp.wall_ns);
    first.source_ns = std::min(first.source_ns, f.stamp.source_ns);
    if (f.bunch_id == 0) continue;
    auto [it, inserted] = first_frame.emplace(f.bunch_id, f.stamp);
    if (!inserted && f.stamp.wall_ns < it->second.wall_ns) it->second = f.stamp;
  }
  return first;
}

/// Fills the arm and end-to-end rows; returns the latest deciding outcome's stamp.
Stamp outcome_latency(const OutcomesByTask& by_task, const StageMap& trajectories,
                      const std::map<std::uint64_t, Stamp>& first_frame, LatencyRow& arm,
                      LatencyRow& end_to_end) {
  Stamp last{std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::min()};
  for (const auto& [id, list] : by_task) {
    const OutcomeRecord& o = *list.front();
    last.wall_ns = std::max(last.wall_ns, o.stamp.wall_ns);
    last.source_ns = std::max(last.source_ns, o.stamp.source_ns);
    if (const auto it = first_frame.find(o.bunch_id); o.bunch_id != 0 && it != first_frame.end()) {
      end_to_end.samples_ms.push_back(ms_between(it->second, o.stamp));
    }
    if (!o.done) continue;
    // The trajectory the arm ran.
    if (const StageRecord* t = revision_run(trajectories, o))
      arm.samples_ms.push_back(ms_between(t->stamp, o.stamp));
  }
  return last;
}

void score_tasks(const OutcomesByTask& by_task, const TruthMap& truths, const StageMap& meta,
                 ChainSummary& s) {
  for (const auto& [id, list] : by_task) {
    const OutcomeRecord& o = *list.front();
    if (!o.done || o.fruits_left < 0) continue;
    const auto t = truths.find(o.bunch_id);
    if (t == truths.end()) continue;
    ScoredTask st;
    st.task_id = id;
    st.whorl = t->second.whorl;
    st.epoch = t->second.epoch;
    st.true_cm = t->second.remaining_length_cm;
    st.planned_cm = o.planned_remaining_length_cm;
    st.achieved_cm = o.achieved_remaining_length_cm;
    if (const StageRecord* m = revision_run(meta, o)) st.fixed_cm = m->fixed_length_cm;
    st.movement_error_mm = o.movement_error_m * 1e3;
    st.fruits_left = o.fruits_left;
    st.fruits_target = t->second.target_fruits_left;
    s.scored.push_back(st);
  }
}

// Per whorl x epoch: the sum of true L and the count.
using TrueLengthSums = std::map<std::pair<int, int>, std::pair<double, int>>;

TrueLengthSums true_length_sums(const std::vector<ScoredTask>& scored) {
  TrueLengthSums sums;
  for (const auto& st : scored) {
    auto& [sum, n] = sums[{st.whorl, st.epoch}];
    sum += st.true_cm;
    ++n;
  }
  return sums;
}

void add_accuracy_rows(const TrueLengthSums& sums, ChainSummary& s) {
  for (const auto& [combination, sum] : sums) {
    std::vector<ScoredTask> cuts;
    std::copy_if(s.scored.begin(), s.scored.end(), std::back_inserter(cuts),
                 [&combination = combination](const ScoredTask& st) {
                   return std::pair(st.whorl, st.epoch) == combination;
                 });
    s.accuracy.push_back(accuracy_of(cuts, combination.first, combination.second));
  }
  s.accuracy.push_back(accuracy_of(s.scored));
  s.chain_msae = s.accuracy.back().chain_msae;
  s.mapping_msae = s.accuracy.back().mapping_msae;
}

void summarize_accuracy(ChainSummary& s) {
  if (s.scored.empty()) return;
  std::vector<double> truth, achieved, planned, trivial, length_error, movement, fruit_error;
  TrueLengthSums sums = true_length_sums(s.scored);
  double left = 0, target = 0;
  std::size_t exact = 0;
  for (const auto& st : s.scored) {
    truth.push_back(st.true_cm);
    achieved.push_back(st.achieved_cm);
    planned.push_back(st.planned_cm);
    const auto& [sum, n] = sums[{st.whorl, st.epoch}];
    trivial.push_back(sum / n);
    length_error.push_back(st.achieved_cm - st.true_cm);
    movement.push_back(st.movement_error_mm);
    fruit_error.push_back(static_cast<double>(st.fruits_left - st.fruits_target));
    left += static_cast<double>(st.fruits_left);
    target += static_cast<double>(st.fruits_target);
    if (st.fruits_left == st.fruits_target) ++exact;
  }
  try {
    s.trivial_msae = mean_scaled_absolute_error(truth, trivial);
  } catch (const std::domain_error&) {
    // A true L of zero: MSAE undefined; the signed errors below still say how the cuts went.
  }
  try {
    s.execution_msae = mean_scaled_absolute_error(planned, achieved);
  } catch (const std::domain_error&) {
    // A planned L of zero: the execution error has no scale.
  }
  add_accuracy_rows(sums, s);
  s.length_error_cm = distribution(length_error);
  s.movement_error_mm = distribution(movement);
  s.fruit_error = distribution(fruit_error);
  const auto n = static_cast<double>(s.scored.size());
  s.fruits_left_mean = left / n;
  s.fruits_target_mean = target / n;
  s.fruits_exact_fraction = static_cast<double>(exact) / n;
}

}  // namespace

ChainSummary ChainBook::summarize() const {
  ChainSummary s;
  const OutcomesByTask by_task = outcomes_by_task(outcomes_, s);
  count_bunches(truths_, by_task, s);
  group_rejections(by_task, s);

  PlanningLatency planning = planning_latency(frames_, parameters_, meta_, trajectories_, s);
  std::map<std::uint64_t, Stamp> first_frame;  // per bunch id
  const Stamp first = first_frames(frames_, first_frame);
  LatencyRow arm{"arm: Trajectory -> TaskOutcome (queue + motion)", {}, {}};
  LatencyRow end_to_end{"end to end: first CameraFrame -> TaskOutcome", {}, {}};
  const Stamp last = outcome_latency(by_task, trajectories_, first_frame, arm, end_to_end);
  for (auto* row : {&planning.fusion, &planning.mapper, &planning.planner, &planning.to_plan, &arm,
                    &end_to_end}) {
    row->ms = distribution(row->samples_ms);
    s.latency.push_back(*row);
  }
  s.revisions = parameters_.size();
  if (!frames_.empty() && !by_task.empty() && last.wall_ns > first.wall_ns) {
    s.wall_span_s = static_cast<double>(last.wall_ns - first.wall_ns) * 1e-9;
    s.source_span_s = static_cast<double>(last.source_ns - first.source_ns) * 1e-9;
    s.throughput_per_s = static_cast<double>(s.completed) / s.wall_span_s;
  }

  score_tasks(by_task, truths_, meta_, s);
  summarize_accuracy(s);
  return s;
}

AccuracyRow accuracy_of(std::span<const ScoredTask> cuts, int whorl, int epoch) {
  AccuracyRow row;
  row.whorl = whorl;
  row.epoch = epoch;
  row.cuts = cuts.size();
  if (cuts.empty()) return row;
  std::vector<double> truth, achieved, planned, fixed;
  std::size_t on_target = 0;
  for (const auto& c : cuts) {
    truth.push_back(c.true_cm);
    achieved.push_back(c.achieved_cm);
    planned.push_back(c.planned_cm);
    if (c.fixed_cm > 0) fixed.push_back(c.fixed_cm);
    const auto off = static_cast<double>(std::abs(c.fruits_left - c.fruits_target));
    if (off <= kFruitsLeftTolerance * static_cast<double>(c.fruits_target)) ++on_target;
  }
  row.fruits_on_target_fraction = static_cast<double>(on_target) / static_cast<double>(cuts.size());
  try {
    row.chain_msae = mean_scaled_absolute_error(truth, achieved);
    row.mapping_msae = mean_scaled_absolute_error(truth, planned);
    if (fixed.size() == truth.size())
      row.fixed_length_msae = mean_scaled_absolute_error(truth, fixed);
  } catch (const std::domain_error&) {
    // A true L of zero: MSAE undefined (the row keeps its count and fruits).
  }
  return row;
}

nlohmann::json AccuracyRow::to_json() const {
  const auto opt = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return {{"whorl", whorl},
          {"epoch", epoch},
          {"cuts", cuts},
          {"chain_msae_L", opt(chain_msae)},
          {"mapping_msae_L", opt(mapping_msae)},
          {"fixed_length_msae_L", opt(fixed_length_msae)},
          {"fruits_on_target_fraction", fruits_on_target_fraction}};
}

nlohmann::json ChainSummary::to_json() const {
  nlohmann::json j;
  j["bunches"] = bunches;
  j["completed"] = completed;
  j["not_completed"] = not_completed;
  j["duplicates"] = duplicates;
  j["missing"] = missing;
  j["missing_ids"] = missing_ids;
  j["duplicate_ids"] = duplicate_ids;
  j["rejections"] = nlohmann::json::array();
  for (const auto& g : rejections) {
    j["rejections"].push_back({{"status", g.status},
                               {"stage", g.stage},
                               {"reason", g.pattern},
                               {"example", g.example},
                               {"count", g.count}});
  }
  j["latency_ms"] = nlohmann::json::array();
  for (const auto& row : latency)
    j["latency_ms"].push_back({{"stage", row.name}, {"wall_ms", row.ms.to_json()}});
  j["wall_span_s"] = wall_span_s;
  j["source_span_s"] = source_span_s;
  j["throughput_bunches_per_s"] = throughput_per_s;
  j["task_parameter_revisions"] = revisions;
  j["replanned_trajectories"] = replanned;
  j["scored"] = scored.size();
  const auto opt = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  j["chain_msae_L"] = opt(chain_msae);
  j["mapping_msae_L"] = opt(mapping_msae);
  j["trivial_msae_L"] = opt(trivial_msae);
  j["execution_msae_L"] = opt(execution_msae);
  j["accuracy"] = nlohmann::json::array();
  for (const auto& row : accuracy) j["accuracy"].push_back(row.to_json());
  j["length_error_cm"] = length_error_cm.to_json();
  j["movement_error_mm"] = movement_error_mm.to_json();
  j["fruit_error"] = fruit_error.to_json();
  j["fruits_left_mean"] = fruits_left_mean;
  j["fruits_target_mean"] = fruits_target_mean;
  j["fruits_exact_fraction"] = fruits_exact_fraction;
  return j;
}

std::string format_summary(const ChainSummary& s) {
  std::string out;
  auto it = std::back_inserter(out);
  fmt::format_to(it,
                 "bunches            {}: {} completed, {} not completed, {} without an outcome, {} "
                 "with more than one\n",
                 s.bunches, s.completed, s.not_completed, s.missing, s.duplicates);
  // Grouped by cause: status, stage and the reason with its numbers as '#'.
  for (const auto& g : s.rejections)
    fmt::format_to(it, "  {:4} {} at {}: {}\n", g.count, g.status, g.stage, g.pattern);
  fmt::format_to(it, "latency (wall ms)  {:50} {:>8} {:>8} {:>8} {:>6}\n", "", "p50", "p99", "max",
                 "n");
  for (const auto& row : s.latency) {
    fmt::format_to(it, "  {:66} {:8.2f} {:8.2f} {:8.2f} {:6}\n", row.name, row.ms.p50, row.ms.p99,
                   row.ms.max, row.ms.count);
  }
  fmt::format_to(
      it, "throughput         {:.2f} bunches/s (wall {:.1f} s, source clock {:.1f} s: {:.1f}x)\n",
      s.throughput_per_s, s.wall_span_s, s.source_span_s,
      s.wall_span_s > 0 ? s.source_span_s / s.wall_span_s : 0.0);
  fmt::format_to(it, "revisions          {} TaskParameters samples, {} re-planned trajectories\n",
                 s.revisions, s.replanned);
  if (s.scored.empty()) {
    fmt::format_to(it, "accuracy           no scored cuts (no DONE outcome with a BunchTruth)\n");
    return out;
  }
  const auto pct = [](const std::optional<double>& v) {
    return v ? fmt::format("{:.1f} %", *v * 100.0) : std::string("n/a");
  };
  fmt::format_to(it,
                 "remaining length   full-chain MSAE {} (achieved cut vs BunchTruth L), mapping "
                 "MSAE {} (planned L), "
                 "execution MSAE {} (achieved vs planned L), trivial {} (batch mean per whorl x "
                 "epoch), {} cuts\n",
                 pct(s.chain_msae), pct(s.mapping_msae), pct(s.execution_msae), pct(s.trivial_msae),
                 s.scored.size());
  fmt::format_to(it, "  MSAE(L)          {:12} {:>5} {:>9} {:>9} {:>13} {:>16}\n", "", "cuts",
                 "chain", "mapping", "fixed length", "fruits in 10 %");
  for (const auto& row : s.accuracy) {
    const std::string name = row.whorl == 0
                                 ? std::string("all")
                                 : fmt::format("whorl {} epoch {}", row.whorl, row.epoch);
    fmt::format_to(it, "    {:27} {:5} {:>9} {:>9} {:>13} {:>14.0f} %\n", name, row.cuts,
                   pct(row.chain_msae), pct(row.mapping_msae), pct(row.fixed_length_msae),
                   row.fruits_on_target_fraction * 100.0);
  }
  fmt::format_to(it,
                 "  length error     achieved - true: mean {:+.2f} cm, p50 {:+.2f}, p99 {:+.2f}, "
                 "range {:+.2f} .. {:+.2f} cm\n",
                 s.length_error_cm.mean, s.length_error_cm.p50, s.length_error_cm.p99,
                 s.length_error_cm.min, s.length_error_cm.max);
  fmt::format_to(it, "movement error     mean {:.4f} mm, p50 {:.4f}, p99 {:.4f}, max {:.4f} mm\n",
                 s.movement_error_mm.mean, s.movement_error_mm.p50, s.movement_error_mm.p99,
                 s.movement_error_mm.max);
  fmt::format_to(it,
                 "fruits left        mean {:.1f} against a target of {:.1f}; left - target p50 "
                 "{:+.0f}, p99 {:+.0f}, exact in {:.0f} %\n",
                 s.fruits_left_mean, s.fruits_target_mean, s.fruit_error.p50, s.fruit_error.p99,
                 s.fruits_exact_fraction * 100.0);
  return out;
}

}  // namespace datethin::report
