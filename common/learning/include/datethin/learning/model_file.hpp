#pragma once
// Model files: a self-describing, versioned JSON header plus the float32 weights in a binary file
// beside it. Loading validates everything and throws ModelFileError naming the file and the fault.
//
// Why a separate binary file rather than base64 inside the JSON: a 21x128 MLP is 1.3 MB of floats;
// base64 would add a third, make the JSON unreadable in reviews and diffs, and cost a decode pass.
// The header keeps the weight count and an FNV-1a checksum, so a missing, truncated or swapped
// weights file is still caught.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "datethin/learning/dataset.hpp"
#include "datethin/learning/kernel_regression.hpp"
#include "datethin/learning/metrics.hpp"
#include "datethin/learning/mlp.hpp"

namespace datethin::learning {

inline constexpr int kModelFormatVersion = 1;
inline constexpr const char* kModelFormatName = "datethin-learning-model";

enum class ModelKind { mlp, kernel };
[[nodiscard]] const char* to_string(ModelKind kind) noexcept;

/// A named parameter with its unit ("cm", "deg", "count", "m", ...).
struct VariableSpec {
  std::string name;
  std::string unit;
  friend bool operator==(const VariableSpec&, const VariableSpec&) = default;
};

/// Per-column statistics of the training data.
struct ColumnSummary {
  std::string name;
  double mean = 0.0;
  double stddev = 0.0;
  double min = 0.0;
  double max = 0.0;
};

struct TrainingSummary {
  std::string data_file;
  Eigen::Index samples = 0;             ///< all tuples handed to training (validation included)
  Eigen::Index validation_samples = 0;  ///< held out for early stopping / model selection
  std::uint64_t seed = 0;
  Eigen::RowVectorXf output_mean;      ///< the trivial predictor, kept for evaluation
  std::vector<ColumnSummary> columns;  ///< inputs then outputs
  nlohmann::json details =
      nlohmann::json::object();  ///< method-specific: grid, epochs, CV table, ...
};

/// Fills samples, output_mean and columns from a training set.
[[nodiscard]] TrainingSummary summarise_training_data(const Dataset& train);

struct ModelHeader {
  int format_version = kModelFormatVersion;
  std::string task;          ///< "thinning", "throwing", ...
  std::optional<int> whorl;  ///< 1..3, thinning only
  std::optional<int> epoch;  ///< 1..3 (season epoch), thinning only
  std::vector<VariableSpec> inputs;
  std::vector<VariableSpec> outputs;
  std::string command;      ///< the command line that made the model
  std::string created_utc;  ///< ISO 8601; filled by save_model when empty
  TrainingSummary training;
  nlohmann::json metrics = nlohmann::json::object();
};

/// A trained mapping plus its description.
class Model {
 public:
  Model() = default;
  Model(ModelHeader header, MlpRegressor mlp);
  Model(ModelHeader header, KernelRegressor kernel);

  [[nodiscard]] const ModelHeader& header() const noexcept { return header_; }
  [[nodiscard]] ModelHeader& header() noexcept { return header_; }
  [[nodiscard]] ModelKind kind() const noexcept;
  [[nodiscard]] const MlpRegressor* mlp() const noexcept {
    return std::get_if<MlpRegressor>(&mapping_);
  }
  [[nodiscard]] const KernelRegressor* kernel() const noexcept {
    return std::get_if<KernelRegressor>(&mapping_);
  }
  /// The mapping of the expected kind; throws std::logic_error for the other kind.
  [[nodiscard]] const MlpRegressor& as_mlp() const;
  [[nodiscard]] const KernelRegressor& as_kernel() const;
  [[nodiscard]] const MinMaxScaler& input_scaler() const noexcept;
  [[nodiscard]] const MinMaxScaler& output_scaler() const noexcept;

  [[nodiscard]] Eigen::RowVectorXf predict(const Eigen::RowVectorXf& x) const;
  [[nodiscard]] Eigen::MatrixXf predict(const Eigen::MatrixXf& rows) const;

  /// True when every input lies within the range seen in training, widened by `margin` times the
  /// range on each side. Never extrapolate silently: callers flag samples for which this is false.
  [[nodiscard]] bool in_domain(const Eigen::RowVectorXf& x, float margin = 0.0F) const;
  /// Names of the inputs outside the training range (empty when in domain); NaN counts as outside.
  [[nodiscard]] std::vector<std::string> out_of_domain_inputs(const Eigen::RowVectorXf& x,
                                                              float margin = 0.0F) const;

 private:
  ModelHeader header_;
  std::variant<MlpRegressor, KernelRegressor> mapping_;
};

class ModelFileError : public std::runtime_error {
 public:
  enum class Reason {
    cannot_open,
    malformed_json,
    wrong_format,
    wrong_version,
    missing_key,
    bad_value,
    shape_mismatch,
    weights_missing,
    truncated_weights,
    checksum_mismatch,
    non_finite,
    write_failed,
  };
  ModelFileError(Reason reason, const std::filesystem::path& file, const std::string& detail);
  [[nodiscard]] Reason reason() const noexcept { return reason_; }
  [[nodiscard]] const std::filesystem::path& file() const noexcept { return file_; }

 private:
  Reason reason_;
  std::filesystem::path file_;
};
[[nodiscard]] const char* to_string(ModelFileError::Reason reason) noexcept;

/// Path of the weights file that belongs to a header: "model.json" -> "model.weights.bin".
[[nodiscard]] std::filesystem::path weights_path_for(const std::filesystem::path& json_path);

/// Writes `json_path` and the weights file beside it. Refuses a model with non-finite values.
void save_model(const Model& model, const std::filesystem::path& json_path);
/// Reads and validates a model; throws ModelFileError.
[[nodiscard]] Model load_model(const std::filesystem::path& json_path);

/// Evaluates `model` on `test` (columns matched by the model's input/output names; throws
/// std::invalid_argument when one is missing) with the units and the trivial predictor (training
/// mean) stored in the model. What `datethin-learn evaluate` prints.
[[nodiscard]] EvaluationReport evaluate_model(const Model& model, const Dataset& test);

/// 64-bit FNV-1a over bytes, as stored in the header ("fnv1a64", 16 hex digits).
[[nodiscard]] std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace datethin::learning
