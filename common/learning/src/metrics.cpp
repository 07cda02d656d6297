#include "datethin/learning/metrics.hpp"

#include <cmath>
#include <stdexcept>

namespace datethin::learning {

const char* to_string(ErrorMeasure measure) noexcept {
  return measure == ErrorMeasure::msae ? "msae" : "mae";
}

ErrorMeasure measure_for_unit(const std::string& unit) noexcept {
  return (unit == "deg" || unit == "rad" || unit == "degree" || unit == "degrees")
             ? ErrorMeasure::mae
             : ErrorMeasure::msae;
}

double mean_absolute_error(const Eigen::VectorXf& truth, const Eigen::VectorXf& estimate) {
  if (truth.size() != estimate.size() || truth.size() == 0)
    throw std::invalid_argument("mean_absolute_error: sizes differ or are empty");
  return (truth.cast<double>() - estimate.cast<double>()).cwiseAbs().mean();
}

double mean_scaled_absolute_error(const Eigen::VectorXf& truth, const Eigen::VectorXf& estimate) {
  if (truth.size() != estimate.size() || truth.size() == 0)
    throw std::invalid_argument("mean_scaled_absolute_error: sizes differ or are empty");
  double sum = 0.0;
  for (Eigen::Index t = 0; t < truth.size(); ++t) {
    const double y = truth(t);
    if (y == 0.0)
      throw std::domain_error("mean_scaled_absolute_error: true value is zero at sample " +
                              std::to_string(t));
    sum += std::abs(y - static_cast<double>(estimate(t))) / std::abs(y);
  }
  return sum / static_cast<double>(truth.size());
}

nlohmann::json EvaluationReport::to_json() const {
  nlohmann::json j;
  j["samples"] = samples;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& o : outputs) {
    const std::string m = to_string(o.measure);
    j[m + "_" + o.name] = o.model;
    j["trivial_" + m + "_" + o.name] = o.trivial;
    if (o.measure != ErrorMeasure::mae) {
      j["mae_" + o.name] = o.model_mae;
      j["trivial_mae_" + o.name] = o.trivial_mae;
    }
    list.push_back({{"name", o.name},
                    {"unit", o.unit},
                    {"measure", m},
                    {"model", o.model},
                    {"trivial", o.trivial},
                    {"model_mae", o.model_mae},
                    {"trivial_mae", o.trivial_mae}});
  }
  j["outputs"] = list;
  return j;
}

EvaluationReport evaluate(const Eigen::MatrixXf& truth, const Eigen::MatrixXf& estimate,
                          const Eigen::RowVectorXf& training_mean,
                          const std::vector<std::string>& output_names,
                          const std::vector<std::string>& output_units) {
  const auto outputs = static_cast<std::size_t>(truth.cols());
  if (estimate.rows() != truth.rows() || estimate.cols() != truth.cols() ||
      training_mean.size() != truth.cols() || output_names.size() != outputs ||
      output_units.size() != outputs)
    throw std::invalid_argument(
        "evaluate: truth, estimate, training mean, names and units disagree in size");
  EvaluationReport report;
  report.samples = truth.rows();
  for (std::size_t k = 0; k < outputs; ++k) {
    const auto c = static_cast<Eigen::Index>(k);
    const Eigen::VectorXf y = truth.col(c);
    const Eigen::VectorXf trivial = Eigen::VectorXf::Constant(y.size(), training_mean(c));
    OutputError e;
    e.name = output_names[k];
    e.unit = output_units[k];
    e.measure = measure_for_unit(e.unit);
    e.model_mae = mean_absolute_error(y, estimate.col(c));
    e.trivial_mae = mean_absolute_error(y, trivial);
    e.model = e.measure == ErrorMeasure::mae ? e.model_mae
                                             : mean_scaled_absolute_error(y, estimate.col(c));
    e.trivial =
        e.measure == ErrorMeasure::mae ? e.trivial_mae : mean_scaled_absolute_error(y, trivial);
    report.outputs.push_back(std::move(e));
  }
  return report;
}

}  // namespace datethin::learning
