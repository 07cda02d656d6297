#include "mapping.hpp"

#include "datethin/runtime/validate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace datethin::mapper {

std::string ModelKey::describe() const {
  if (task == "thinning")
    return task + " whorl " + std::to_string(whorl) + " epoch " + std::to_string(epoch);
  return task;
}

std::string unit_for(const std::string& name) {
  static const std::map<std::string, std::string> units{
      {"FL", "count"}, {"LS", "cm"},     {"WS", "cm"},    {"AS", "deg"}, {"FD", "cm"}, {"L", "cm"},
      {"r", "m"},      {"alpha", "deg"}, {"beta", "deg"}, {"h", "m"},    {"R", "m"}};
  const auto it = units.find(name);
  return it == units.end() ? "1" : it->second;
}

namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + what);
}

// Which task input feeds each of the model's inputs; each must be one the task provides, once.
std::vector<std::size_t> input_sources(const std::vector<learning::VariableSpec>& model_inputs,
                                       const std::vector<std::string>& task_inputs,
                                       const std::filesystem::path& path) {
  std::vector<std::size_t> out;
  for (const auto& v : model_inputs) {
    const auto it = std::find(task_inputs.begin(), task_inputs.end(), v.name);
    if (it == task_inputs.end()) {
      std::string known;
      for (const auto& n : task_inputs) known += (known.empty() ? "" : ", ") + n;
      fail(path, "model input '" + v.name + "' is not one the task provides (" + known + ")");
    }
    const auto source = static_cast<std::size_t>(it - task_inputs.begin());
    if (std::find(out.begin(), out.end(), source) != out.end())
      fail(path, "model lists input '" + v.name + "' twice");
    out.push_back(source);
  }
  if (out.empty()) fail(path, "model has no inputs");
  return out;
}

std::vector<Eigen::Index> columns_for(const std::vector<std::string>& wanted,
                                      const std::vector<learning::VariableSpec>& have,
                                      const char* what, const std::filesystem::path& path) {
  std::vector<Eigen::Index> out;
  for (const auto& name : wanted) {
    const auto it =
        std::find_if(have.begin(), have.end(), [&](const auto& v) { return v.name == name; });
    if (it == have.end()) fail(path, std::string("model has no ") + what + " '" + name + "'");
    out.push_back(static_cast<Eigen::Index>(it - have.begin()));
  }
  return out;
}

}  // namespace

LoadedModel prepare_model(learning::Model model, const std::filesystem::path& path) {
  const auto& h = model.header();
  LoadedModel m;
  m.path = path;
  m.model_id = path.filename().string();
  m.key.task = h.task;
  if (h.task == "thinning") {
    if (!h.whorl || !h.epoch || *h.whorl < 1 || *h.whorl > 3 || *h.epoch < 1 || *h.epoch > 3) {
      fail(path, "a thinning model needs whorl and epoch in 1..3");
    }
    m.key.whorl = *h.whorl;
    m.key.epoch = *h.epoch;
    m.input_sources = input_sources(h.inputs, kThinningInputs, path);
    m.output_columns = columns_for(kThinningOutputs, h.outputs, "output", path);
    // The fixed-length predictor every summary scores the chain against.
    const Eigen::Index l = m.output_columns.front();
    if (h.training.output_mean.size() != static_cast<Eigen::Index>(h.outputs.size()) ||
        !std::isfinite(h.training.output_mean(l))) {
      fail(path, "model has no finite training mean of L (training.output_mean)");
    }
    m.fixed_length_cm = static_cast<double>(h.training.output_mean(l));
  } else if (h.task == "throwing") {
    m.input_sources = input_sources(h.inputs, kThrowingInputs, path);
    m.output_columns = columns_for(kThrowingOutputs, h.outputs, "output", path);
  } else {
    fail(path, "unknown task '" + h.task + "' (thinning or throwing)");
  }
  m.model = std::move(model);
  return m;
}

bool LoadedModel::uses_input(const std::string& name) const {
  const auto& known = key.task == "thinning" ? kThinningInputs : kThrowingInputs;
  return std::any_of(input_sources.begin(), input_sources.end(),
                     [&](std::size_t i) { return known[i] == name; });
}

ModelRegistry::LoadReport ModelRegistry::load_directory(const std::filesystem::path& directory) {
  LoadReport report;
  std::error_code ec;
  if (!std::filesystem::is_directory(directory, ec)) {
    report.errors.push_back(directory.string() +
                            ": model directory does not exist or is not a directory");
    return report;
  }
  std::vector<std::filesystem::path> headers;
  for (const auto& e : std::filesystem::directory_iterator(directory)) {
    if (e.is_regular_file() && e.path().extension() == ".json") headers.push_back(e.path());
  }
  std::sort(headers.begin(), headers.end());  // deterministic order, so duplicate reports are too
  for (const auto& p : headers) {
    try {
      add(prepare_model(learning::load_model(p), p));
      report.loaded.push_back(p.filename().string());
    } catch (const std::exception& e) {
      // ModelFileError names the file at fault, which may be the weights file: lead with the
      // header, the name an operator looks for in the directory.
      std::string message = e.what();
      if (message.rfind(p.string(), 0) != 0) message = p.string() + ": " + message;
      report.errors.push_back(std::move(message));
    }
  }
  return report;
}

void ModelRegistry::add(LoadedModel model) {
  if (const auto it = models_.find(model.key); it != models_.end()) {
    throw std::runtime_error(model.path.string() + ": a second model for " + model.key.describe() +
                             " (first: " + it->second.path.string() + ")");
  }
  const ModelKey key = model.key;
  models_.emplace(key, std::move(model));
}

const LoadedModel* ModelRegistry::find(const ModelKey& key) const {
  const auto it = models_.find(key);
  return it == models_.end() ? nullptr : &it->second;
}

std::vector<ModelKey> ModelRegistry::keys() const {
  std::vector<ModelKey> out;
  for (const auto& [k, m] : models_) out.push_back(k);
  return out;
}

// ---- Geometry ------------------------------------------------------------------------------

Eigen::Vector3d cut_direction(double spikelet_angle_deg,
                              const Eigen::Quaterniond& camera_orientation) {
  const double a = spikelet_angle_deg * std::numbers::pi / 180.0;
  const Eigen::Vector3d in_camera(-std::sin(a), std::cos(a), 0.0);
  return (camera_orientation.normalized() * in_camera).normalized();
}

Eigen::Vector3d thinning_goal(const Eigen::Vector3d& bundling_point_m, double remaining_length_cm,
                              const Eigen::Vector3d& direction) {
  return bundling_point_m + remaining_length_cm / 100.0 * direction;
}

// ---- Mapping -------------------------------------------------------------------------------

std::string describe_quality_flags(std::uint32_t flags) {
  static const std::pair<std::uint32_t, const char*> names[] = {
      {quality::kCutByBorder, "QUALITY_CUT_BY_BORDER"},
      {quality::kFewSpikeletPixels, "QUALITY_FEW_SPIKELET_PIXELS"},
      {quality::kRangeImplausible, "QUALITY_RANGE_IMPLAUSIBLE"},
      {quality::kNoSonar, "QUALITY_NO_SONAR"},
      {quality::kContextUnknown, "QUALITY_CONTEXT_UNKNOWN"},
      {quality::kFirstFruitletUnmeasured, "QUALITY_FIRST_FRUITLET_UNMEASURED"},
      {quality::kAxisAboveHorizontal, "QUALITY_AXIS_ABOVE_HORIZONTAL"}};
  std::string out;
  std::uint32_t known = 0;
  for (const auto& [bit, name] : names) {
    known |= bit;
    if (flags & bit) out += (out.empty() ? "" : "|") + std::string(name);
  }
  if (flags & ~known)
    out += (out.empty() ? "" : "|") + std::string("bits 0x") + [&] {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%x", flags & ~known);
      return std::string(buf);
    }();
  return out;
}

namespace {

constexpr std::uint32_t kKnownQualityFlags =
    127;  // QUALITY_CUT_BY_BORDER .. QUALITY_AXIS_ABOVE_HORIZONTAL
constexpr double kMaxSpikeletSideCm = 500.0;  // a bunch's rectangle side; real ones are below 1.5 m
constexpr double kMaxLandingRadiusM =
    50.0;  // a soft ball thrown by an HP6-class arm lands far closer

runtime::Refusal mapper_refusal(runtime::RefusalCode code, std::string reason) {
  return {runtime::Stage::mapper, code, std::move(reason)};
}
runtime::Refusal invalid_task(std::string reason) {
  return mapper_refusal(runtime::RefusalCode::invalid_input, std::move(reason));
}

// Runs the model on the task's inputs (task order) and returns the task's outputs (task order).
template <class R>
runtime::Result<Eigen::RowVectorXf> run_model(const LoadedModel& m,
                                              const std::vector<double>& task_inputs,
                                              const Settings& settings, R& result) {
  Eigen::RowVectorXf x(static_cast<Eigen::Index>(m.model.header().inputs.size()));
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    x(k) = static_cast<float>(task_inputs[m.input_sources[static_cast<std::size_t>(k)]]);
  }
  result.model_id = m.model_id;
  result.out_of_domain = m.model.out_of_domain_inputs(x, settings.domain_margin);
  result.in_domain = result.out_of_domain.empty();
  const Eigen::RowVectorXf y = m.model.predict(x);
  Eigen::RowVectorXf out(static_cast<Eigen::Index>(m.output_columns.size()));
  for (std::size_t j = 0; j < m.output_columns.size(); ++j)
    out(static_cast<Eigen::Index>(j)) = y(m.output_columns[j]);
  if (!out.allFinite()) {
    return mapper_refusal(runtime::RefusalCode::model_failed,
                          "model " + m.model_id + " gave a non-finite output");
  }
  return out;
}

}  // namespace

runtime::Result<ThinningResult> map_thinning(const ThinningInput& in, const ModelRegistry& models,
                                             const Settings& settings) {
  // In kThinningInputs order.
  const double inputs[] = {in.fruitlet_load, in.spikelet_length_cm, in.spikelet_width_cm,
                           in.spikelet_angle_deg, in.first_fruitlet_distance_cm};
  const char* names[] = {"fruitlet_load", "spikelet_length_cm", "spikelet_width_cm",
                         "spikelet_angle_deg", "first_fruitlet_distance_cm"};
  static_assert(std::size(inputs) == std::size(names));
  for (std::size_t i = 0; i < std::size(inputs); ++i) {
    if (!std::isfinite(inputs[i])) return invalid_task(std::string(names[i]) + " is not finite");
  }
  if (!in.bundling_point_m.allFinite()) return invalid_task("bundling_point_m is not finite");
  if (!in.camera_orientation.coeffs().allFinite())
    return invalid_task("camera_pose.orientation is not finite");
  if (const std::uint32_t unknown = in.quality_flags & ~kKnownQualityFlags) {
    std::ostringstream hex;
    hex << std::hex << unknown;
    return invalid_task("quality_flags has unknown bits 0x" + hex.str());
  }
  if (const auto bad = in.quality_flags & settings.reject_quality_flags) {
    return invalid_task("quality flags say not to trust the task parameters: " +
                        describe_quality_flags(bad));
  }
  // The cut is laid off along the axis, downward: an axis above the horizontal is no bunch hanging.
  if (in.quality_flags & quality::kAxisAboveHorizontal) {
    return invalid_task(
        "the spikelets' axis points above the horizontal (QUALITY_AXIS_ABOVE_HORIZONTAL)");
  }
  runtime::Validator v(runtime::Stage::mapper);
  const Eigen::Vector3d& b = in.bundling_point_m;
  v.in_range("fruitlet_load", in.fruitlet_load, 0.0, runtime::limits::kMaxFruitletLoad)
      .positive("spikelet_length_cm", in.spikelet_length_cm)
      .in_range("spikelet_length_cm", in.spikelet_length_cm, 0.0, kMaxSpikeletSideCm)
      .in_range("spikelet_width_cm", in.spikelet_width_cm, 0.0, kMaxSpikeletSideCm)
      .in_range("first_fruitlet_distance_cm", in.first_fruitlet_distance_cm, 0.0,
                runtime::limits::kMaxFirstFruitletDistanceCm)
      .distance_at_most("bundling_point_m", b.x(), b.y(), b.z(),
                        runtime::limits::kMaxDistanceFromBaseM);
  if (!v.ok()) return *v.refusal();
  if (in.spikelet_angle_deg <= -90.0 || in.spikelet_angle_deg > 90.0) {
    std::ostringstream angle;
    angle << in.spikelet_angle_deg;
    return invalid_task("spikelet_angle_deg = " + angle.str() + " is outside (-90, 90]");
  }
  if (std::abs(in.camera_orientation.norm() - 1.0) > settings.quaternion_tolerance) {
    return invalid_task("camera_pose.orientation is not a unit quaternion (norm " +
                        std::to_string(in.camera_orientation.norm()) + ")");
  }
  const ModelKey key{"thinning", in.whorl, in.epoch};
  if (in.whorl < 1 || in.whorl > 3 || in.epoch < 1 || in.epoch > 3) {
    return mapper_refusal(runtime::RefusalCode::no_model,
                          "no model: whorl/epoch unknown (whorl " + std::to_string(in.whorl) +
                              ", epoch " + std::to_string(in.epoch) + ")");
  }
  const LoadedModel* m = models.find(key);
  if (m == nullptr)
    return mapper_refusal(runtime::RefusalCode::no_model, "no model for " + key.describe());
  if ((in.quality_flags & quality::kFirstFruitletUnmeasured) && m->uses_input("FD")) {
    return invalid_task("model " + m->model_id +
                        " needs FD and the first fruitlet was not measured "
                        "(QUALITY_FIRST_FRUITLET_UNMEASURED)");
  }

  ThinningResult r;
  const auto y =
      run_model(*m, std::vector<double>(std::begin(inputs), std::end(inputs)), settings, r);
  if (!y) return y.refusal();
  r.remaining_length_cm = static_cast<double>((*y)(0));
  r.fixed_length_cm = m->fixed_length_cm;
  if (r.remaining_length_cm <= 0.0) {
    return mapper_refusal(runtime::RefusalCode::model_failed,
                          "model " + m->model_id + " predicted a non-positive remaining length " +
                              std::to_string(r.remaining_length_cm) + " cm");
  }
  r.cut_direction = cut_direction(in.spikelet_angle_deg, in.camera_orientation);
  r.goal_m = thinning_goal(in.bundling_point_m, r.remaining_length_cm, r.cut_direction);
  return r;
}

runtime::Result<ThrowingResult> map_throwing(const ThrowingInput& in, const ModelRegistry& models,
                                             const Settings& settings) {
  if (!std::isfinite(in.landing_radius_m)) return invalid_task("landing_radius_m is not finite");
  if (!std::isfinite(in.landing_angle_deg)) return invalid_task("landing_angle_deg is not finite");
  runtime::Validator v(runtime::Stage::mapper);
  v.positive("landing_radius_m", in.landing_radius_m)
      .in_range("landing_radius_m", in.landing_radius_m, 0.0, kMaxLandingRadiusM)
      .in_range("landing_angle_deg", in.landing_angle_deg, -180.0, 180.0);
  if (!v.ok()) return *v.refusal();
  const LoadedModel* m = models.find(ModelKey{"throwing", 0, 0});
  if (m == nullptr) return mapper_refusal(runtime::RefusalCode::no_model, "no model for throwing");
  ThrowingResult r;
  const auto y = run_model(*m, {in.landing_radius_m, in.landing_angle_deg}, settings, r);
  if (!y) return y.refusal();
  r.throw_angle_deg = static_cast<double>((*y)(0));
  r.throw_height_m = static_cast<double>((*y)(1));
  r.throw_radius_m = static_cast<double>((*y)(2));
  r.duration_s = settings.throw_duration_s;
  return r;
}

}  // namespace datethin::mapper
