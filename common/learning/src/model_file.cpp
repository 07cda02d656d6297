#include "datethin/learning/model_file.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

namespace datethin::learning {

static_assert(std::endian::native == std::endian::little,
              "weights files are little-endian float32");

namespace {

using json = nlohmann::json;
using Reason = ModelFileError::Reason;

constexpr char kWeightsMagic[8] = {'D', 'T', 'L', 'W', 'G', 'T', '0', '1'};
constexpr std::size_t kWeightsHeaderBytes = 8 + 4 + 4 + 8;  // magic, version, reserved, count

json to_json_array(const Eigen::RowVectorXf& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(static_cast<double>(v(i)));
  return a;
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

std::string hex64(std::uint64_t v) {
  std::ostringstream s;
  s << std::hex;
  s.width(16);
  s.fill('0');
  s << v;
  return s.str();
}

/// Typed access to the header with errors that name the key path and the file.
class Reader {
 public:
  explicit Reader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(Reason reason, const std::string& detail) const {
    throw ModelFileError(reason, file_, detail);
  }

  const json& at(const json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object()) fail(Reason::bad_value, "'" + path + "' is not an object");
    const auto it = j.find(key);
    if (it == j.end()) fail(Reason::missing_key, "missing key '" + join(path, key) + "'");
    return *it;
  }
  double number(const json& j, const std::string& key, const std::string& path) const {
    const json& v = at(j, key, path);
    if (!v.is_number()) fail(Reason::bad_value, "'" + join(path, key) + "' is not a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(Reason::non_finite, "'" + join(path, key) + "' is not finite");
    return d;
  }
  long long integer(const json& j, const std::string& key, const std::string& path) const {
    const json& v = at(j, key, path);
    if (!v.is_number_integer())
      fail(Reason::bad_value, "'" + join(path, key) + "' is not an integer");
    return v.get<long long>();
  }
  std::string text(const json& j, const std::string& key, const std::string& path) const {
    const json& v = at(j, key, path);
    if (!v.is_string()) fail(Reason::bad_value, "'" + join(path, key) + "' is not a string");
    return v.get<std::string>();
  }
  Eigen::RowVectorXf vector(const json& j, const std::string& key, const std::string& path,
                            Eigen::Index size) const {
    const json& v = at(j, key, path);
    const std::string p = join(path, key);
    if (!v.is_array()) fail(Reason::bad_value, "'" + p + "' is not an array");
    if (static_cast<Eigen::Index>(v.size()) != size)
      fail(Reason::shape_mismatch, "'" + p + "' has " + std::to_string(v.size()) +
                                       " values, expected " + std::to_string(size));
    Eigen::RowVectorXf out(size);
    for (Eigen::Index i = 0; i < size; ++i) {
      const json& e = v[static_cast<std::size_t>(i)];
      if (!e.is_number())
        fail(Reason::bad_value, "'" + p + "[" + std::to_string(i) + "]' is not a number");
      out(i) = static_cast<float>(e.get<double>());
      if (!std::isfinite(out(i)))
        fail(Reason::non_finite, "'" + p + "[" + std::to_string(i) + "]' is not finite");
    }
    return out;
  }
  std::optional<int> optional_index(const json& j, const std::string& key) const {
    const json& v = at(j, key, "");
    if (v.is_null()) return std::nullopt;
    if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 3)
      fail(Reason::bad_value, "'" + key + "' must be 1, 2, 3 or null");
    return static_cast<int>(v.get<long long>());
  }
  std::vector<VariableSpec> variables(const json& j, const std::string& key) const {
    const json& v = at(j, key, "");
    if (!v.is_array() || v.empty())
      fail(Reason::bad_value, "'" + key + "' must be a non-empty array");
    std::vector<VariableSpec> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string p = key + "[" + std::to_string(i) + "]";
      VariableSpec s{text(v[i], "name", p), text(v[i], "unit", p)};
      if (s.name.empty()) fail(Reason::bad_value, "'" + p + ".name' is empty");
      out.push_back(std::move(s));
    }
    return out;
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::filesystem::path file_;
};

AlignedFloats pack_weights(const Model& model) {
  if (const auto* m = model.mlp()) return m->network.parameters();
  const KernelRegressor* kp = model.kernel();
  if (kp == nullptr) return {};
  const KernelRegressor& k = *kp;
  AlignedFloats out(static_cast<std::size_t>(k.centres.size() + k.coefficients.size()));
  std::memcpy(out.data(), k.centres.data(),
              static_cast<std::size_t>(k.centres.size()) * sizeof(float));
  std::memcpy(out.data() + k.centres.size(), k.coefficients.data(),
              static_cast<std::size_t>(k.coefficients.size()) * sizeof(float));
  return out;
}

std::uint64_t checksum(const AlignedFloats& values) {
  return fnv1a64(
      {reinterpret_cast<const std::uint8_t*>(values.data()), values.size() * sizeof(float)});
}

json summary_to_json(const TrainingSummary& t) {
  json columns = json::array();
  for (const auto& c : t.columns)
    columns.push_back(
        {{"name", c.name}, {"mean", c.mean}, {"std", c.stddev}, {"min", c.min}, {"max", c.max}});
  return {{"data_file", t.data_file},
          {"samples", t.samples},
          {"validation_samples", t.validation_samples},
          {"seed", t.seed},
          {"output_mean", to_json_array(t.output_mean)},
          {"columns", columns},
          {"details", t.details}};
}

}  // namespace

const char* to_string(ModelKind kind) noexcept {
  return kind == ModelKind::mlp ? "mlp" : "kernel";
}

const char* to_string(ModelFileError::Reason reason) noexcept {
  switch (reason) {
    case Reason::cannot_open:
      return "cannot_open";
    case Reason::malformed_json:
      return "malformed_json";
    case Reason::wrong_format:
      return "wrong_format";
    case Reason::wrong_version:
      return "wrong_version";
    case Reason::missing_key:
      return "missing_key";
    case Reason::bad_value:
      return "bad_value";
    case Reason::shape_mismatch:
      return "shape_mismatch";
    case Reason::weights_missing:
      return "weights_missing";
    case Reason::truncated_weights:
      return "truncated_weights";
    case Reason::checksum_mismatch:
      return "checksum_mismatch";
    case Reason::non_finite:
      return "non_finite";
    case Reason::write_failed:
      return "write_failed";
  }
  return "unknown";
}

ModelFileError::ModelFileError(Reason reason, const std::filesystem::path& file,
                               const std::string& detail)
    : std::runtime_error(file.string() + ": " + detail + " [" + to_string(reason) + "]"),
      reason_(reason),
      file_(file) {}

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes) noexcept {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (const std::uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001B3ULL;
  }
  return h;
}

TrainingSummary summarise_training_data(const Dataset& train) {
  TrainingSummary s;
  s.samples = train.size();
  s.output_mean = train.outputs.colwise().mean();
  const Eigen::MatrixXd all = train.tuples().cast<double>();
  const auto names = train.tuple_names();
  for (Eigen::Index c = 0; c < all.cols(); ++c) {
    const Eigen::VectorXd col = all.col(c);
    const double mean = col.mean();
    const double var =
        all.rows() > 1 ? (col.array() - mean).square().sum() / static_cast<double>(all.rows() - 1)
                       : 0.0;
    s.columns.push_back(
        {names[static_cast<std::size_t>(c)], mean, std::sqrt(var), col.minCoeff(), col.maxCoeff()});
  }
  return s;
}

Model::Model(ModelHeader header, MlpRegressor mlp)
    : header_(std::move(header)), mapping_(std::move(mlp)) {}
Model::Model(ModelHeader header, KernelRegressor kernel)
    : header_(std::move(header)), mapping_(std::move(kernel)) {}

ModelKind Model::kind() const noexcept {
  return std::holds_alternative<MlpRegressor>(mapping_) ? ModelKind::mlp : ModelKind::kernel;
}

const MlpRegressor& Model::as_mlp() const {
  if (const auto* m = std::get_if<MlpRegressor>(&mapping_)) return *m;
  throw std::logic_error("model is a kernel model, not an MLP");
}
const KernelRegressor& Model::as_kernel() const {
  if (const auto* k = std::get_if<KernelRegressor>(&mapping_)) return *k;
  throw std::logic_error("model is an MLP, not a kernel model");
}

const MinMaxScaler& Model::input_scaler() const noexcept {
  return std::visit([](const auto& m) -> const MinMaxScaler& { return m.input_scaler; }, mapping_);
}
const MinMaxScaler& Model::output_scaler() const noexcept {
  return std::visit([](const auto& m) -> const MinMaxScaler& { return m.output_scaler; }, mapping_);
}

Eigen::RowVectorXf Model::predict(const Eigen::RowVectorXf& x) const {
  return std::visit([&](const auto& m) { return Eigen::RowVectorXf(m.predict(x)); }, mapping_);
}
Eigen::MatrixXf Model::predict(const Eigen::MatrixXf& rows) const {
  return std::visit([&](const auto& m) { return Eigen::MatrixXf(m.predict(rows)); }, mapping_);
}

std::vector<std::string> Model::out_of_domain_inputs(const Eigen::RowVectorXf& x,
                                                     float margin) const {
  const MinMaxScaler& s = input_scaler();
  if (x.size() != s.features())
    throw std::invalid_argument("in_domain: expected " + std::to_string(s.features()) +
                                " inputs, got " + std::to_string(x.size()));
  std::vector<std::string> out;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const float pad = margin * (s.max(i) - s.min(i));
    // Written so that NaN fails the test.
    if (!(x(i) >= s.min(i) - pad && x(i) <= s.max(i) + pad))
      out.push_back(static_cast<std::size_t>(i) < header_.inputs.size()
                        ? header_.inputs[static_cast<std::size_t>(i)].name
                        : "input " + std::to_string(i));
  }
  return out;
}

bool Model::in_domain(const Eigen::RowVectorXf& x, float margin) const {
  return out_of_domain_inputs(x, margin).empty();
}

std::filesystem::path weights_path_for(const std::filesystem::path& json_path) {
  std::filesystem::path p = json_path;
  p.replace_extension(".weights.bin");
  return p;
}

namespace {

/// Refuses a model that would not load back; returns its weights in file order.
AlignedFloats saveable_weights(const Model& model, const std::filesystem::path& json_path) {
  const ModelHeader& h = model.header();
  const auto fail = [&](const std::string& what) {
    throw ModelFileError(Reason::write_failed, json_path, what);
  };
  if (h.task.empty()) fail("header has no task");
  const MinMaxScaler& in = model.input_scaler();
  const MinMaxScaler& out = model.output_scaler();
  if (static_cast<Eigen::Index>(h.inputs.size()) != in.features() ||
      static_cast<Eigen::Index>(h.outputs.size()) != out.features())
    fail("header inputs/outputs do not match the model's sizes");
  if (h.training.output_mean.size() != out.features())
    fail("training.output_mean does not match the output count");
  AlignedFloats weights = pack_weights(model);
  for (const float w : weights)
    if (!std::isfinite(w)) fail("model holds a NaN or infinite weight");
  return weights;
}

json variables_to_json(const std::vector<VariableSpec>& variables) {
  json out = json::array();
  for (const auto& v : variables) out.push_back({{"name", v.name}, {"unit", v.unit}});
  return out;
}

/// The "architecture" object, and in `layout` how the weights file orders the floats.
json architecture_to_json(const Model& model, std::string& layout) {
  if (const auto* m = model.mlp()) {
    const auto& a = m->network.architecture();
    layout = "per layer from the input: weights (out x in, column-major) then biases (out)";
    return {{"hidden_layers", a.hidden_layers},
            {"neurons", a.neurons},
            {"activation", "relu"},
            {"output_activation", "linear"},
            {"layer_sizes", a.layer_sizes()},
            {"parameters", a.parameter_count()}};
  }
  if (const auto* k = model.kernel()) {
    layout =
        "centres (inputs x centres, column-major, normalised) then coefficients (centres x "
        "outputs, column-major)";
    return {{"method", to_string(k->method)},
            {"kernel", "gaussian"},
            {"bandwidth", static_cast<double>(k->bandwidth)},
            {"ridge", static_cast<double>(k->ridge)},
            {"centres", k->centres.cols()},
            {"offset", to_json_array(k->offset)}};
  }
  return json();
}

json normalisation_to_json(const MinMaxScaler& in, const MinMaxScaler& out) {
  return {{"method", "min-max"},
          {"input_min", to_json_array(in.min)},
          {"input_max", to_json_array(in.max)},
          {"output_min", to_json_array(out.min)},
          {"output_max", to_json_array(out.max)}};
}

json input_ranges_to_json(const std::vector<VariableSpec>& inputs, const MinMaxScaler& in) {
  json ranges = json::array();
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    ranges.push_back({{"name", inputs[i].name},
                      {"min", static_cast<double>(in.min(c))},
                      {"max", static_cast<double>(in.max(c))}});
  }
  return ranges;
}

json header_to_json(const Model& model, const AlignedFloats& weights,
                    const std::filesystem::path& bin_path) {
  const ModelHeader& h = model.header();
  const MinMaxScaler& in = model.input_scaler();
  json j;
  j["format"] = kModelFormatName;
  j["format_version"] = kModelFormatVersion;
  j["task"] = h.task;
  j["whorl"] = h.whorl ? json(*h.whorl) : json(nullptr);
  j["epoch"] = h.epoch ? json(*h.epoch) : json(nullptr);
  j["kind"] = to_string(model.kind());
  j["inputs"] = variables_to_json(h.inputs);
  j["outputs"] = variables_to_json(h.outputs);
  std::string layout;
  if (json a = architecture_to_json(model, layout); !a.is_null()) j["architecture"] = a;
  j["normalisation"] = normalisation_to_json(in, model.output_scaler());
  j["input_ranges"] = input_ranges_to_json(h.inputs, in);
  j["training"] = summary_to_json(h.training);
  j["metrics"] = h.metrics;
  j["command"] = h.command;
  j["created_utc"] = h.created_utc.empty() ? utc_now() : h.created_utc;
  j["weights"] = {{"file", bin_path.filename().string()},
                  {"dtype", "float32"},
                  {"byte_order", "little"},
                  {"count", weights.size()},
                  {"fnv1a64", hex64(checksum(weights))},
                  {"layout", layout}};
  return j;
}

// Writes under a temporary name, then renames: a crash never leaves a half-written model.
template <typename Body>
void write_atomically(const std::filesystem::path& target, const Body& body) {
  std::filesystem::path tmp = target;
  tmp += ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw ModelFileError(Reason::write_failed, target, "cannot open for writing");
    body(f);
    f.flush();
    if (!f) throw ModelFileError(Reason::write_failed, target, "write failed");
  }
  std::filesystem::rename(tmp, target);
}

void write_weights(std::ofstream& f, const AlignedFloats& weights) {
  const std::uint32_t version = 1, reserved = 0;
  const std::uint64_t count = weights.size();
  f.write(kWeightsMagic, sizeof(kWeightsMagic));
  f.write(reinterpret_cast<const char*>(&version), sizeof(version));
  f.write(reinterpret_cast<const char*>(&reserved), sizeof(reserved));
  f.write(reinterpret_cast<const char*>(&count), sizeof(count));
  f.write(reinterpret_cast<const char*>(weights.data()),
          static_cast<std::streamsize>(weights.size() * sizeof(float)));
}

}  // namespace

void save_model(const Model& model, const std::filesystem::path& json_path) {
  const AlignedFloats weights = saveable_weights(model, json_path);
  const std::filesystem::path bin_path = weights_path_for(json_path);
  const json j = header_to_json(model, weights, bin_path);
  // The weights first: a header is never in place before the weights it names.
  write_atomically(bin_path, [&](std::ofstream& f) { write_weights(f, weights); });
  write_atomically(json_path, [&](std::ofstream& f) { f << j.dump(2) << '\n'; });
}

EvaluationReport evaluate_model(const Model& model, const Dataset& test) {
  const ModelHeader& h = model.header();
  const auto column = [](const std::vector<std::string>& names, const std::string& wanted,
                         const char* what) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == wanted) return static_cast<Eigen::Index>(i);
    throw std::invalid_argument(std::string("evaluate_model: test set has no ") + what + " '" +
                                wanted + "'");
  };
  Eigen::MatrixXf x(test.size(), static_cast<Eigen::Index>(h.inputs.size()));
  Eigen::MatrixXf y(test.size(), static_cast<Eigen::Index>(h.outputs.size()));
  std::vector<std::string> names, units;
  for (std::size_t i = 0; i < h.inputs.size(); ++i)
    x.col(static_cast<Eigen::Index>(i)) =
        test.inputs.col(column(test.input_names, h.inputs[i].name, "input"));
  for (std::size_t i = 0; i < h.outputs.size(); ++i) {
    y.col(static_cast<Eigen::Index>(i)) =
        test.outputs.col(column(test.output_names, h.outputs[i].name, "output"));
    names.push_back(h.outputs[i].name);
    units.push_back(h.outputs[i].unit);
  }
  return evaluate(y, model.predict(x), h.training.output_mean, names, units);
}

namespace {

json parse_header(const Reader& r, const std::filesystem::path& json_path) {
  json j;
  std::error_code ec;
  if (std::filesystem::is_directory(json_path, ec))
    r.fail(Reason::cannot_open, "is a directory, not a model header");
  std::ifstream f(json_path);
  if (!f) r.fail(Reason::cannot_open, "cannot open model header");
  try {
    j = json::parse(f);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e400
    r.fail(Reason::malformed_json, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) r.fail(Reason::malformed_json, "top level is not a JSON object");
  if (r.text(j, "format", "") != kModelFormatName)
    r.fail(Reason::wrong_format, "'format' is not '" + std::string(kModelFormatName) + "'");
  const long long version = r.integer(j, "format_version", "");
  if (version != kModelFormatVersion)
    r.fail(Reason::wrong_version, "format_version " + std::to_string(version) +
                                      " is not supported (this build reads " +
                                      std::to_string(kModelFormatVersion) + ")");
  return j;
}

/// Task, whorl, epoch, variables and provenance; returns the "kind" ("mlp" or "kernel").
std::string read_identity(const Reader& r, const json& j, ModelHeader& h) {
  h.task = r.text(j, "task", "");
  if (h.task.empty()) r.fail(Reason::bad_value, "'task' is empty");
  h.whorl = r.optional_index(j, "whorl");
  h.epoch = r.optional_index(j, "epoch");
  h.inputs = r.variables(j, "inputs");
  h.outputs = r.variables(j, "outputs");
  h.command = r.text(j, "command", "");
  h.created_utc = r.text(j, "created_utc", "");
  const std::string kind = r.text(j, "kind", "");
  if (kind != "mlp" && kind != "kernel")
    r.fail(Reason::bad_value, "'kind' must be 'mlp' or 'kernel', not '" + kind + "'");
  return kind;
}

struct Scalers {
  MinMaxScaler in;
  MinMaxScaler out;
};

Scalers read_normalisation(const Reader& r, const json& j, Eigen::Index n_in, Eigen::Index n_out) {
  const json& norm = r.at(j, "normalisation", "");
  if (r.text(norm, "method", "normalisation") != "min-max")
    r.fail(Reason::bad_value, "'normalisation.method' must be 'min-max'");
  Scalers s{{r.vector(norm, "input_min", "normalisation", n_in),
             r.vector(norm, "input_max", "normalisation", n_in)},
            {r.vector(norm, "output_min", "normalisation", n_out),
             r.vector(norm, "output_max", "normalisation", n_out)}};
  if ((s.in.max.array() < s.in.min.array()).any() || (s.out.max.array() < s.out.min.array()).any())
    r.fail(Reason::bad_value, "normalisation has a maximum below its minimum");
  return s;
}

/// "input_ranges" repeats the input normalisation for readers; it must agree with it.
void check_input_ranges(const Reader& r, const json& j, const std::vector<VariableSpec>& inputs,
                        const MinMaxScaler& in) {
  const json& ranges = r.at(j, "input_ranges", "");
  if (!ranges.is_array() || ranges.size() != inputs.size())
    r.fail(Reason::shape_mismatch, "'input_ranges' must list one range per input");
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const std::string p = "input_ranges[" + std::to_string(i) + "]";
    const auto c = static_cast<Eigen::Index>(i);
    if (r.text(ranges[i], "name", p) != inputs[i].name)
      r.fail(Reason::bad_value, "'" + p + ".name' does not match inputs");
    if (static_cast<float>(r.number(ranges[i], "min", p)) != in.min(c) ||
        static_cast<float>(r.number(ranges[i], "max", p)) != in.max(c))
      r.fail(Reason::bad_value, "'" + p + "' disagrees with normalisation.input_min/max");
  }
}

TrainingSummary read_training(const Reader& r, const json& j, Eigen::Index n_out) {
  TrainingSummary s;
  const json& t = r.at(j, "training", "");
  s.data_file = r.text(t, "data_file", "training");
  s.samples = static_cast<Eigen::Index>(r.integer(t, "samples", "training"));
  s.validation_samples = static_cast<Eigen::Index>(r.integer(t, "validation_samples", "training"));
  s.seed = r.at(t, "seed", "training").is_number_unsigned()
               ? r.at(t, "seed", "training").get<std::uint64_t>()
               : static_cast<std::uint64_t>(r.integer(t, "seed", "training"));
  s.output_mean = r.vector(t, "output_mean", "training", n_out);
  const json& cols = r.at(t, "columns", "training");
  if (!cols.is_array()) r.fail(Reason::bad_value, "'training.columns' is not an array");
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const std::string p = "training.columns[" + std::to_string(i) + "]";
    s.columns.push_back({r.text(cols[i], "name", p), r.number(cols[i], "mean", p),
                         r.number(cols[i], "std", p), r.number(cols[i], "min", p),
                         r.number(cols[i], "max", p)});
  }
  s.details = r.at(t, "details", "training");
  return s;
}

MlpArchitecture read_mlp_architecture(const Reader& r, const json& a, Eigen::Index n_in,
                                      Eigen::Index n_out) {
  // Range-checked before narrowing to int: 2^32 + 1 hidden layers must not pass as 1.
  const long long hidden_layers = r.integer(a, "hidden_layers", "architecture");
  const long long neurons = r.integer(a, "neurons", "architecture");
  if (hidden_layers <= 0 || neurons <= 0 || hidden_layers > 10000 || neurons > 100000)
    r.fail(Reason::bad_value,
           "'architecture' needs positive hidden_layers (at most 10000) and neurons (at most "
           "100000)");
  const MlpArchitecture arch{static_cast<int>(n_in), static_cast<int>(n_out),
                             static_cast<int>(hidden_layers), static_cast<int>(neurons)};
  if (r.text(a, "activation", "architecture") != "relu" ||
      r.text(a, "output_activation", "architecture") != "linear")
    r.fail(Reason::bad_value, "only relu hidden layers with a linear output are supported");
  const json& sizes = r.at(a, "layer_sizes", "architecture");
  if (!sizes.is_array() || sizes != json(arch.layer_sizes()))
    r.fail(Reason::shape_mismatch,
           "'architecture.layer_sizes' does not match inputs, outputs, hidden_layers and neurons");
  const std::size_t expected = arch.parameter_count();
  if (static_cast<std::size_t>(r.integer(a, "parameters", "architecture")) != expected)
    r.fail(Reason::shape_mismatch, "'architecture.parameters' is not " + std::to_string(expected));
  return arch;
}

/// Everything of the kernel model but its centres and coefficients; returns the centre count.
Eigen::Index read_kernel_architecture(const Reader& r, const json& a, Eigen::Index n_out,
                                      KernelRegressor& kr) {
  try {
    kr.method = kernel_method_from_string(r.text(a, "method", "architecture"));
  } catch (const std::invalid_argument& e) {
    r.fail(Reason::bad_value, e.what());
  }
  if (r.text(a, "kernel", "architecture") != "gaussian")
    r.fail(Reason::bad_value, "only the gaussian kernel is supported");
  kr.bandwidth = static_cast<float>(r.number(a, "bandwidth", "architecture"));
  kr.ridge = static_cast<float>(r.number(a, "ridge", "architecture"));
  kr.offset = r.vector(a, "offset", "architecture", n_out);
  const long long centres = r.integer(a, "centres", "architecture");
  if (centres <= 0 || centres > 10'000'000)
    r.fail(Reason::bad_value, "'architecture.centres' must be in 1..10000000");
  return static_cast<Eigen::Index>(centres);
}

/// The "weights" object's path to the binary file, once its type and count are checked.
std::filesystem::path weights_file_of(const Reader& r, const json& w,
                                      const std::filesystem::path& json_path,
                                      std::size_t expected) {
  if (r.text(w, "dtype", "weights") != "float32" || r.text(w, "byte_order", "weights") != "little")
    r.fail(Reason::bad_value, "weights must be little-endian float32");
  const long long count = r.integer(w, "count", "weights");
  if (count < 0 || static_cast<std::size_t>(count) != expected)
    r.fail(Reason::shape_mismatch, "'weights.count' is " + std::to_string(count) +
                                       " but the architecture needs " + std::to_string(expected));
  const std::string file = r.text(w, "file", "weights");
  if (file.empty() || std::filesystem::path(file).filename() != std::filesystem::path(file))
    r.fail(Reason::bad_value, "'weights.file' must be a plain file name beside the header");
  return json_path.parent_path() / file;
}

/// Opens the weights file and checks its header; returns the file's size in bytes.
std::size_t open_weights(const Reader& rb, const std::filesystem::path& bin_path,
                         const std::filesystem::path& json_path, std::size_t expected,
                         std::ifstream& bf) {
  std::error_code ec;
  if (std::filesystem::exists(bin_path, ec) && !std::filesystem::is_regular_file(bin_path, ec))
    rb.fail(Reason::weights_missing,
            "weights path is not a regular file (named by " + json_path.string() + ")");
  bf.open(bin_path, std::ios::binary);
  if (!bf)
    rb.fail(Reason::weights_missing,
            "weights file missing or unreadable (named by " + json_path.string() + ")");
  bf.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(bf.tellg());
  bf.seekg(0);
  if (size < kWeightsHeaderBytes)
    rb.fail(Reason::truncated_weights, "weights file is shorter than its header");
  char magic[8];
  std::uint32_t bin_version = 0, reserved = 0;
  std::uint64_t bin_count = 0;
  bf.read(magic, sizeof(magic));
  bf.read(reinterpret_cast<char*>(&bin_version), sizeof(bin_version));
  bf.read(reinterpret_cast<char*>(&reserved), sizeof(reserved));
  bf.read(reinterpret_cast<char*>(&bin_count), sizeof(bin_count));
  if (std::memcmp(magic, kWeightsMagic, sizeof(magic)) != 0)
    rb.fail(Reason::wrong_format, "not a datethin weights file (bad magic)");
  if (bin_version != 1)
    rb.fail(Reason::wrong_version,
            "weights file version " + std::to_string(bin_version) + " is not supported");
  if (bin_count != expected)
    rb.fail(Reason::shape_mismatch, "weights file holds " + std::to_string(bin_count) +
                                        " floats, the header needs " + std::to_string(expected));
  return size;
}

/// The weights: the count from the architecture, the header and the binary file must all agree.
AlignedFloats read_weights(const Reader& r, const json& j, const std::filesystem::path& json_path,
                           std::size_t expected) {
  const json& w = r.at(j, "weights", "");
  const std::filesystem::path bin_path = weights_file_of(r, w, json_path, expected);
  const Reader rb(bin_path);
  std::ifstream bf;
  const std::size_t size = open_weights(rb, bin_path, json_path, expected, bf);
  const std::size_t payload = expected * sizeof(float);
  if (size < kWeightsHeaderBytes + payload)
    rb.fail(Reason::truncated_weights,
            "weights file is truncated: " + std::to_string(size - kWeightsHeaderBytes) + " of " +
                std::to_string(payload) + " bytes");
  if (size > kWeightsHeaderBytes + payload)
    rb.fail(Reason::shape_mismatch, "weights file has trailing bytes");
  AlignedFloats weights(expected);
  bf.read(reinterpret_cast<char*>(weights.data()), static_cast<std::streamsize>(payload));
  if (!bf) rb.fail(Reason::truncated_weights, "weights file read failed");
  if (hex64(checksum(weights)) != r.text(w, "fnv1a64", "weights"))
    rb.fail(Reason::checksum_mismatch,
            "weights checksum does not match 'weights.fnv1a64' in " + json_path.string());
  for (std::size_t i = 0; i < weights.size(); ++i)
    if (!std::isfinite(weights[i]))
      rb.fail(Reason::non_finite, "weight " + std::to_string(i) + " is NaN or infinite");
  return weights;
}

Model kernel_model(const Reader& r, ModelHeader h, KernelRegressor kr, const Scalers& s,
                   Eigen::Index n_centres, const AlignedFloats& weights) {
  const auto n_in = static_cast<Eigen::Index>(h.inputs.size());
  const auto n_out = static_cast<Eigen::Index>(h.outputs.size());
  kr.input_scaler = s.in;
  kr.output_scaler = s.out;
  kr.centres.resize(n_in, n_centres);
  kr.coefficients.resize(n_centres, n_out);
  std::memcpy(kr.centres.data(), weights.data(),
              static_cast<std::size_t>(kr.centres.size()) * sizeof(float));
  std::memcpy(kr.coefficients.data(), weights.data() + kr.centres.size(),
              static_cast<std::size_t>(kr.coefficients.size()) * sizeof(float));
  try {
    kr.validate();
  } catch (const std::invalid_argument& e) {
    r.fail(Reason::bad_value, e.what());
  }
  return Model(std::move(h), std::move(kr));
}

}  // namespace

Model load_model(const std::filesystem::path& json_path) {
  const Reader r(json_path);
  const json j = parse_header(r, json_path);
  ModelHeader h;
  const std::string kind = read_identity(r, j, h);
  const auto n_in = static_cast<Eigen::Index>(h.inputs.size());
  const auto n_out = static_cast<Eigen::Index>(h.outputs.size());
  const Scalers scalers = read_normalisation(r, j, n_in, n_out);
  check_input_ranges(r, j, h.inputs, scalers.in);
  h.training = read_training(r, j, n_out);
  h.metrics = r.at(j, "metrics", "");
  if (!h.metrics.is_object()) r.fail(Reason::bad_value, "'metrics' is not an object");

  const json& a = r.at(j, "architecture", "");
  if (kind == "mlp") {
    const MlpArchitecture arch = read_mlp_architecture(r, a, n_in, n_out);
    AlignedFloats weights = read_weights(r, j, json_path, arch.parameter_count());
    MlpRegressor m{scalers.in, scalers.out, Mlp(arch, std::move(weights))};
    return Model(std::move(h), std::move(m));
  }
  KernelRegressor kr;
  const Eigen::Index n_centres = read_kernel_architecture(r, a, n_out, kr);
  // Allocated only once the weights file is known to hold them.
  const std::size_t expected =
      static_cast<std::size_t>(n_centres) * static_cast<std::size_t>(n_in + n_out);
  const AlignedFloats weights = read_weights(r, j, json_path, expected);
  return kernel_model(r, std::move(h), std::move(kr), scalers, n_centres, weights);
}

}  // namespace datethin::learning
