// Fuzz target: a model file pair (models/*.json + *.weights.bin) through learning::load_model, then
// one prediction. Input layout: the header's JSON text, a NUL byte, the weights file's bytes (no
// NUL: no weights file). Both are written to a scratch directory as model.json and
// model.weights.bin, since load_model reads files by path.
//
// The checksum: an FNV-1a over the floats cannot be guessed by mutation, so when the header's
// weights.fnv1a64 is the string "auto" the harness puts in the true checksum of the payload (the
// bytes after the 24-byte weights header) before writing; the seeds do that, so the fuzzer reaches
// the code after the checksum check. Any other value is written unchanged.
#include "fuzz_support.hpp"

#include "datethin/learning/model_file.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace datethin;
  const std::span<const std::uint8_t> input(data, size);
  const auto nul = std::find(input.begin(), input.end(), std::uint8_t{0});
  std::string header(input.begin(), nul);
  const bool has_weights = nul != input.end();
  const std::span<const std::uint8_t> weights =
      has_weights ? input.subspan(static_cast<std::size_t>(nul - input.begin()) + 1)
                  : std::span<const std::uint8_t>{};

  nlohmann::json j = nlohmann::json::parse(header, nullptr, false);
  if (!j.is_discarded() && j.is_object() && j.contains("weights") && j["weights"].is_object() &&
      j["weights"].value("fnv1a64", "") == "auto") {
    const auto payload =
        weights.size() > 24 ? weights.subspan(24) : std::span<const std::uint8_t>{};
    std::ostringstream hex;
    hex << std::hex << std::setw(16) << std::setfill('0') << learning::fnv1a64(payload);
    j["weights"]["fnv1a64"] = hex.str();
    header = j.dump();
  }

  const auto& dir = fuzz::scratch_dir();
  const auto json_path = dir / "model.json";
  const auto bin_path = dir / "model.weights.bin";
  fuzz::write_file(json_path,
                   {reinterpret_cast<const std::uint8_t*>(header.data()), header.size()});
  std::filesystem::remove(bin_path);
  if (has_weights) fuzz::write_file(bin_path, weights);

  try {
    const learning::Model model = learning::load_model(json_path);
    const auto inputs = static_cast<Eigen::Index>(model.header().inputs.size());
    const auto outputs = static_cast<Eigen::Index>(model.header().outputs.size());
    fuzz::require(inputs > 0 && outputs > 0, "a loaded model has inputs and outputs");
    const Eigen::RowVectorXf x = model.input_scaler().min;
    const Eigen::RowVectorXf y = model.predict(x);
    fuzz::require(y.size() == outputs, "a prediction has one value per output");
    (void)model.in_domain(x);
    fuzz::note("loaded: " + std::string(learning::to_string(model.kind())) + " model");
  } catch (const learning::ModelFileError& e) {
    const std::string what = e.what();
    fuzz::note(what);
    fuzz::require(what.find("model.json") != std::string::npos ||
                      what.find("model.weights.bin") != std::string::npos,
                  "errors name the file");
  }
  return 0;
}
