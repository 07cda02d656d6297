#pragma once
// The main job's figures from what a run recorded, without DDS: every sample is reduced to a small
// record (task id, revision, header time stamps, outcome values), the records are matched by task
// id and revision (and CameraFrame by camera id + frame sequence), and the summary is computed:
// completed / rejected (grouped by stage and reason), exactly-once checks, per-stage latency from
// the headers' wall-clock stamps, throughput, MSAE of the remaining length against BunchTruth,
// movement error, fruits left against the target.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace datethin::report {

// ---- Statistics ----------------------------------------------------------------------------
// Quantiles are runtime::quantile (datethin/runtime/quantile.hpp), as in every bench.

struct Distribution {
  std::size_t count = 0;
  double mean = 0.0, min = 0.0, p50 = 0.0, p99 = 0.0, max = 0.0;
  [[nodiscard]] nlohmann::json to_json() const;
};
// All zero with count 0 for an empty set.
[[nodiscard]] Distribution distribution(const std::vector<double>& values);

// Thesis eq. 10: (1/n) sum |truth - estimate| / |truth|, a fraction. Throws std::invalid_argument
// when the sizes differ or the set is empty, std::domain_error when a true value is zero.
[[nodiscard]] double mean_scaled_absolute_error(std::span<const double> truth,
                                                std::span<const double> estimate);

// A rejection reason with every run of digits (and decimal point inside it) replaced by '#', so
// "no spikelets found in the frame (12 spikelet pixels)" and "(40 ...)" fall into one group.
[[nodiscard]] std::string reason_pattern(std::string_view reason);

// ---- Records (one per recorded sample) -------------------------------------------------------
struct Stamp {
  std::int64_t wall_ns = 0;    // header.wall_time_ns
  std::int64_t source_ns = 0;  // header.source_time_ns (SimClock time when one runs)
};

struct FrameRecord {
  std::string camera_id;
  std::uint64_t frame_sequence = 0;
  std::uint64_t bunch_id = 0;
  Stamp stamp;
};

struct ParametersRecord {
  std::uint64_t task_id = 0;
  std::uint32_t revision = 0;
  std::string camera_id;  // the frame it was computed from
  std::uint64_t frame_sequence = 0;
  Stamp stamp;
};

// MetaParameters or Trajectory.
struct StageRecord {
  std::uint64_t task_id = 0;
  std::uint32_t revision = 0;
  bool replanned = false;  // Trajectory only
  Stamp stamp;
  double fixed_length_cm = 0.0;  // MetaParameters only: the model's training mean of L (0: none)
};

struct OutcomeRecord {
  std::uint64_t task_id = 0;
  std::uint32_t revision = 0;
  bool done = false;
  std::string status;  // enum name, "STATUS_DONE"
  std::string stage;   // "STAGE_ARM"
  std::string reason;
  std::uint64_t bunch_id = 0;
  double movement_error_m = 0.0;
  double planned_remaining_length_cm = 0.0;
  double achieved_remaining_length_cm = 0.0;
  double true_remaining_length_cm = 0.0;
  long fruits_left = -1;  // -1: not scored (no BunchTruth at the arm)
  long fruits_target = -1;
  Stamp stamp;
};

struct TruthRecord {
  std::uint64_t bunch_id = 0;
  int whorl = 0;
  int epoch = 0;
  double remaining_length_cm = 0.0;
  long target_fruits_left = 0;
  Stamp stamp;
};

// ---- Summary ---------------------------------------------------------------------------------
struct RejectionGroup {
  std::string status, stage, pattern, example;
  std::size_t count = 0;
};

struct LatencyRow {
  std::string name;                // "fusion: CameraFrame -> TaskParameters"
  std::vector<double> samples_ms;  // wall clock
  Distribution ms;
};

struct ScoredTask {
  std::uint64_t task_id = 0;
  int whorl = 0, epoch = 0;
  double true_cm = 0, planned_cm = 0, achieved_cm = 0;
  double fixed_cm =
      0;  // the fixed-length predictor the mapper carried (0: no MetaParameters recorded)
  double movement_error_mm = 0;
  long fruits_left = 0, fruits_target = 0;
};

// A cut's fruits left count as on target within this share of the target (issue 19's goal).
inline constexpr double kFruitsLeftTolerance = 0.1;

// The accuracy of a set of scored cuts: one whorl x epoch, or all of them (whorl = epoch = 0).
struct AccuracyRow {
  int whorl = 0, epoch = 0;
  std::size_t cuts = 0;
  std::optional<double> chain_msae;    // achieved L vs true L
  std::optional<double> mapping_msae;  // planned L vs true L
  std::optional<double>
      fixed_length_msae;  // MetaParameters.fixed_length_cm vs true L (every cut needs one)
  double fruits_on_target_fraction = 0;  // |left - target| <= kFruitsLeftTolerance * target
  [[nodiscard]] nlohmann::json to_json() const;
};
// Empty optionals where the set is empty or a true L is zero.
[[nodiscard]] AccuracyRow accuracy_of(std::span<const ScoredTask> cuts, int whorl = 0,
                                      int epoch = 0);

struct ChainSummary {
  std::size_t bunches = 0;        // BunchTruth ids, or distinct task ids when no truth was recorded
  std::size_t completed = 0;      // STATUS_DONE
  std::size_t not_completed = 0;  // rejected, failed, cancelled, timed out
  std::size_t duplicates = 0;     // task ids with more than one outcome
  std::size_t missing = 0;        // bunches without an outcome
  std::vector<std::uint64_t> missing_ids, duplicate_ids;
  std::vector<RejectionGroup> rejections;  // largest group first
  std::vector<LatencyRow> latency;
  double wall_span_s = 0;       // first CameraFrame to last TaskOutcome, wall clock
  double source_span_s = 0;     // the same on the source clock (simulated time with SimClock)
  double throughput_per_s = 0;  // completed / wall_span_s
  std::size_t revisions = 0;    // TaskParameters samples (more than bunches: re-estimates)
  std::size_t replanned = 0;    // Trajectory samples with `replanned`
  // Accuracy, over tasks DONE and scored (fruits_left >= 0) with a BunchTruth.
  std::vector<ScoredTask> scored;
  std::optional<double> chain_msae;      // achieved L vs true L
  std::optional<double> mapping_msae;    // planned L (the model's) vs true L
  std::optional<double> execution_msae;  // achieved L vs planned L: the arm's share of the error
  std::optional<double> trivial_msae;    // per whorl x epoch mean of true L in this batch vs true L
  std::vector<AccuracyRow> accuracy;     // per whorl x epoch present, in order, then all (0, 0)
  Distribution length_error_cm;          // achieved - true, signed
  Distribution movement_error_mm;
  Distribution fruit_error;  // left - target, signed
  double fruits_left_mean = 0, fruits_target_mean = 0, fruits_exact_fraction = 0;
  [[nodiscard]] nlohmann::json to_json() const;
};

// Collects records in any order and matches them.
class ChainBook {
 public:
  void add_frame(FrameRecord r);
  void add_parameters(ParametersRecord r);
  void add_meta(StageRecord r);
  void add_trajectory(StageRecord r);
  void add_outcome(OutcomeRecord r);
  void add_truth(TruthRecord r);

  [[nodiscard]] ChainSummary summarize() const;
  [[nodiscard]] const std::vector<OutcomeRecord>& outcomes() const { return outcomes_; }
  [[nodiscard]] const std::map<std::uint64_t, TruthRecord>& truths() const { return truths_; }

 private:
  using FrameKey = std::pair<std::string, std::uint64_t>;
  using TaskKey = std::pair<std::uint64_t, std::uint32_t>;
  std::map<FrameKey, FrameRecord> frames_;
  std::map<TaskKey, ParametersRecord> parameters_;
  std::map<TaskKey, StageRecord> meta_;
  std::map<TaskKey, StageRecord> trajectories_;
  std::vector<OutcomeRecord> outcomes_;
  std::map<std::uint64_t, TruthRecord> truths_;
};

// The summary as the text the main job prints (a few aligned lines).
[[nodiscard]] std::string format_summary(const ChainSummary& s);

}  // namespace datethin::report
