#pragma once
// Error measures of the thesis: MAE (eq. 9) for angles, MSAE (eq. 10) for distances, per output,
// always beside the trivial predictor (the training mean) on the same test set.
#include <Eigen/Core>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace datethin::learning {

enum class ErrorMeasure {
  msae,  ///< mean scaled absolute error, (1/n) sum |y - y_hat| / |y|, a fraction (0.026 = 2.6 %)
  mae,   ///< mean absolute error, (1/n) sum |y - y_hat|, in the output's unit
};

[[nodiscard]] const char* to_string(ErrorMeasure measure) noexcept;
/// Angles (unit "deg" or "rad") are judged by MAE, everything else by MSAE (thesis 5.5).
[[nodiscard]] ErrorMeasure measure_for_unit(const std::string& unit) noexcept;

/// Thesis eq. 9.
[[nodiscard]] double mean_absolute_error(const Eigen::VectorXf& truth,
                                         const Eigen::VectorXf& estimate);
/// Thesis eq. 10 (divides by |y_t|, so the sign of a negative distance does not flip the error).
/// Throws std::domain_error when a true value is zero.
[[nodiscard]] double mean_scaled_absolute_error(const Eigen::VectorXf& truth,
                                                const Eigen::VectorXf& estimate);

struct OutputError {
  std::string name;
  std::string unit;
  ErrorMeasure measure = ErrorMeasure::msae;
  double model = 0.0;    ///< the model's error by `measure`
  double trivial = 0.0;  ///< the training-mean predictor's error by `measure`, same test set
  double model_mae = 0.0;
  double trivial_mae = 0.0;
};

struct EvaluationReport {
  Eigen::Index samples = 0;
  std::vector<OutputError> outputs;

  /// {"samples": n, "msae_L": ..., "trivial_msae_L": ..., "mae_L": ..., "outputs": [...]}
  [[nodiscard]] nlohmann::json to_json() const;
};

/// Compares `estimate` with `truth` (samples x outputs) per output; `training_mean` is the trivial
/// predictor (one value per output), `units` decide the measure (see measure_for_unit).
[[nodiscard]] EvaluationReport evaluate(const Eigen::MatrixXf& truth,
                                        const Eigen::MatrixXf& estimate,
                                        const Eigen::RowVectorXf& training_mean,
                                        const std::vector<std::string>& output_names,
                                        const std::vector<std::string>& output_units);

}  // namespace datethin::learning
