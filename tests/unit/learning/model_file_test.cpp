#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "datethin/learning/model_file.hpp"
#include "test_support.hpp"

namespace dl = datethin::learning;
namespace fs = std::filesystem;
using Reason = dl::ModelFileError::Reason;

namespace {

dl::ModelHeader header_for(const dl::Dataset& train) {
  dl::ModelHeader h;
  h.task = "thinning";
  h.whorl = 1;
  h.epoch = 2;
  h.inputs = {{"a", "cm"}, {"b", "deg"}};
  h.outputs = {{"y", "cm"}};
  h.command = "meta-mapper train --data train.csv";
  h.training = dl::summarise_training_data(train);
  h.training.data_file = "train.csv";
  h.training.seed = 7;
  h.metrics = {{"msae_y", 0.01}};
  return h;
}

dl::Model small_mlp_model() {
  const dl::Dataset train = dl::test::smooth_dataset(80, 3);
  dl::TrainingOptions options;
  options.max_epochs = 10;
  auto trained = dl::train_mlp(train, {2, 8, 0.01F}, options, 1);
  return {header_for(train), std::move(trained.model)};
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}
void write_json(const fs::path& p, const nlohmann::json& j) {
  std::ofstream(p) << j.dump(2);
}

std::vector<char> read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void write_bytes(const fs::path& p, const std::vector<char>& b) {
  std::ofstream(p, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
}

/// Expects load_model to fail with `reason` and a message naming `file`.
void expect_rejected(const fs::path& json, Reason reason, const fs::path& file,
                     const std::string& words = {}) {
  try {
    (void)dl::load_model(json);
    ADD_FAILURE() << "loaded a corrupt model, expected " << dl::to_string(reason);
  } catch (const dl::ModelFileError& e) {
    EXPECT_EQ(e.reason(), reason) << e.what();
    EXPECT_THAT(std::string(e.what()), testing::HasSubstr(file.string())) << e.what();
    if (!words.empty()) {
      EXPECT_THAT(std::string(e.what()), testing::HasSubstr(words)) << e.what();
    }
  }
}

class LearningCorruptModel : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = dl::test::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    json_path = dir / "model.json";
    bin_path = dl::weights_path_for(json_path);
    dl::save_model(small_mlp_model(), json_path);
  }
  fs::path dir, json_path, bin_path;
};

}  // namespace

TEST(LearningModelFile, MlpRoundTripGivesBitIdenticalPredictions) {
  const fs::path dir = dl::test::temp_dir("mlp_round_trip");
  const dl::Model model = small_mlp_model();
  dl::save_model(model, dir / "m.json");
  EXPECT_TRUE(fs::exists(dir / "m.weights.bin"));
  const dl::Model loaded = dl::load_model(dir / "m.json");
  EXPECT_EQ(loaded.kind(), dl::ModelKind::mlp);
  const dl::Dataset probe = dl::test::smooth_dataset(50, 9);
  const Eigen::MatrixXf a = model.predict(probe.inputs), b = loaded.predict(probe.inputs);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * static_cast<std::size_t>(a.size())), 0);
  EXPECT_TRUE(loaded.as_mlp().network.parameters() == model.as_mlp().network.parameters());
  const auto& h = loaded.header();
  EXPECT_EQ(h.task, "thinning");
  EXPECT_EQ(h.whorl, 1);
  EXPECT_EQ(h.epoch, 2);
  EXPECT_EQ(h.inputs, model.header().inputs);
  EXPECT_EQ(h.outputs[0].unit, "cm");
  EXPECT_EQ(h.command, "meta-mapper train --data train.csv");
  EXPECT_EQ(h.training.samples, 80);
  EXPECT_EQ(h.training.output_mean, model.header().training.output_mean);
  EXPECT_EQ(h.metrics["msae_y"], 0.01);
  EXPECT_FALSE(h.created_utc.empty());
}

TEST(LearningModelFile, KernelRoundTripGivesBitIdenticalPredictions) {
  const fs::path dir = dl::test::temp_dir("kernel_round_trip");
  const dl::Dataset train = dl::test::smooth_dataset(60, 4);
  for (const auto method : {dl::KernelMethod::nadaraya_watson, dl::KernelMethod::kernel_ridge}) {
    auto k = method == dl::KernelMethod::kernel_ridge ? dl::fit_kernel_ridge(train)
                                                      : dl::fit_nadaraya_watson(train);
    const dl::Model model(header_for(train), std::move(k));
    dl::save_model(model, dir / "k.json");
    const dl::Model loaded = dl::load_model(dir / "k.json");
    ASSERT_EQ(loaded.kind(), dl::ModelKind::kernel);
    EXPECT_TRUE(loaded.as_kernel().method == method);
    EXPECT_THROW((void)loaded.as_mlp(), std::logic_error);
    const dl::Dataset probe = dl::test::smooth_dataset(30, 9);
    const Eigen::MatrixXf a = model.predict(probe.inputs), b = loaded.predict(probe.inputs);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * static_cast<std::size_t>(a.size())),
              0);
  }
}

TEST(LearningModelFile, EvaluateModelMatchesColumnsByNameAndUsesTheStoredTrivialPredictor) {
  const dl::Model model = small_mlp_model();
  dl::Dataset test = dl::test::smooth_dataset(40, 12);
  const auto report = dl::evaluate_model(model, test);
  ASSERT_EQ(report.outputs.size(), 1U);
  const auto expected = dl::evaluate(test.outputs, model.predict(test.inputs),
                                     model.header().training.output_mean, {"y"}, {"cm"});
  EXPECT_EQ(report.outputs[0].model, expected.outputs[0].model);
  EXPECT_EQ(report.outputs[0].trivial, expected.outputs[0].trivial);
  // Columns in another order are found by name.
  std::swap(test.input_names[0], test.input_names[1]);
  const Eigen::MatrixXf swapped = test.inputs.rowwise().reverse();
  test.inputs = swapped;
  EXPECT_EQ(dl::evaluate_model(model, test).outputs[0].model, expected.outputs[0].model);
  test.output_names[0] = "z";
  EXPECT_THROW((void)dl::evaluate_model(model, test), std::invalid_argument);
}

TEST(LearningModelFile, InDomainUsesTheTrainingInputRanges) {
  const dl::Model model = small_mlp_model();
  const auto& s = model.input_scaler();
  EXPECT_TRUE(model.in_domain(s.min));
  EXPECT_TRUE(model.in_domain((s.min + s.max) / 2.0F));
  Eigen::RowVectorXf outside = s.max;
  outside(1) += 0.05F;
  EXPECT_FALSE(model.in_domain(outside));
  EXPECT_EQ(model.out_of_domain_inputs(outside), std::vector<std::string>{"b"});
  EXPECT_TRUE(model.in_domain(outside, 0.1F));  // within a 10 % margin
  Eigen::RowVectorXf nan = s.min;
  nan(0) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(model.in_domain(nan));
  EXPECT_THROW((void)model.in_domain(Eigen::RowVectorXf::Zero(3)), std::invalid_argument);
}

TEST(LearningModelFile, SaveRefusesNonFiniteWeights) {
  dl::Model model = small_mlp_model();
  auto mlp = model.as_mlp();
  mlp.network.mutable_parameters()[3] = std::numeric_limits<float>::quiet_NaN();
  const dl::Model bad(model.header(), mlp);
  EXPECT_THROW(dl::save_model(bad, dl::test::temp_dir("nan_save") / "m.json"), dl::ModelFileError);
}

TEST_F(LearningCorruptModel, WrongVersionIsRejected) {
  auto j = read_json(json_path);
  j["format_version"] = 99;
  write_json(json_path, j);
  expect_rejected(json_path, Reason::wrong_version, json_path, "format_version 99");
}

TEST_F(LearningCorruptModel, MissingKeyIsNamed) {
  auto j = read_json(json_path);
  j["normalisation"].erase("output_max");
  write_json(json_path, j);
  expect_rejected(json_path, Reason::missing_key, json_path, "normalisation.output_max");
}

TEST_F(LearningCorruptModel, ShapeMismatchBetweenArchitectureAndWeightsIsRejected) {
  auto j = read_json(json_path);
  j["architecture"]["neurons"] = 9;
  write_json(json_path, j);
  expect_rejected(json_path, Reason::shape_mismatch, json_path, "layer_sizes");
}

TEST_F(LearningCorruptModel, NormalisationOfTheWrongLengthIsRejected) {
  auto j = read_json(json_path);
  j["normalisation"]["input_min"].push_back(1.0);
  write_json(json_path, j);
  expect_rejected(json_path, Reason::shape_mismatch, json_path, "normalisation.input_min");
}

TEST_F(LearningCorruptModel, TruncatedWeightsAreRejected) {
  auto bytes = read_bytes(bin_path);
  bytes.resize(bytes.size() - 10);
  write_bytes(bin_path, bytes);
  expect_rejected(json_path, Reason::truncated_weights, bin_path, "truncated");
}

TEST_F(LearningCorruptModel, FlippedWeightByteFailsTheChecksum) {
  auto bytes = read_bytes(bin_path);
  bytes[40] = static_cast<char>(bytes[40] ^ 0x10);
  write_bytes(bin_path, bytes);
  expect_rejected(json_path, Reason::checksum_mismatch, bin_path);
}

TEST_F(LearningCorruptModel, NanWeightIsRejectedEvenWithAMatchingChecksum) {
  auto bytes = read_bytes(bin_path);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bytes.data() + 24 + 4 * 5, &nan, sizeof(float));  // after the 24-byte file header
  write_bytes(bin_path, bytes);
  auto j = read_json(json_path);
  const auto* payload = reinterpret_cast<const std::uint8_t*>(bytes.data() + 24);
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(dl::fnv1a64({payload, bytes.size() - 24})));
  j["weights"]["fnv1a64"] = hex;
  write_json(json_path, j);
  expect_rejected(json_path, Reason::non_finite, bin_path, "weight 5");
}

TEST_F(LearningCorruptModel, NanInTheHeaderIsRejected) {
  auto j = read_json(json_path);
  j["normalisation"]["output_min"][0] = nullptr;  // what a JSON writer makes of NaN
  write_json(json_path, j);
  expect_rejected(json_path, Reason::bad_value, json_path, "normalisation.output_min[0]");
}

TEST_F(LearningCorruptModel, MissingWeightsFileIsRejected) {
  fs::remove(bin_path);
  expect_rejected(json_path, Reason::weights_missing, bin_path);
}

TEST_F(LearningCorruptModel, MalformedJsonAndWrongFormatAreRejected) {
  { std::ofstream(json_path) << "{\"format\": "; }
  expect_rejected(json_path, Reason::malformed_json, json_path);
  write_json(json_path, {{"format", "something-else"}});
  expect_rejected(json_path, Reason::wrong_format, json_path);
  expect_rejected(dir / "absent.json", Reason::cannot_open, dir / "absent.json");
}

TEST_F(LearningCorruptModel, BadWhorlAndInputRangeDisagreementAreRejected) {
  auto j = read_json(json_path);
  j["whorl"] = 4;
  write_json(json_path, j);
  expect_rejected(json_path, Reason::bad_value, json_path, "whorl");
  j["whorl"] = 1;
  j["input_ranges"][0]["max"] = 1e6;
  write_json(json_path, j);
  expect_rejected(json_path, Reason::bad_value, json_path, "input_ranges[0]");
}

namespace {
/// Rewrites the 24-byte weights file header: magic, version, count.
void patch_weights_header(const fs::path& bin, const char* magic, std::uint32_t version,
                          std::uint64_t count) {
  auto bytes = read_bytes(bin);
  std::memcpy(bytes.data(), magic, 8);
  std::memcpy(bytes.data() + 8, &version, 4);
  std::memcpy(bytes.data() + 16, &count, 8);
  write_bytes(bin, bytes);
}
std::uint64_t weight_count(const fs::path& json) {
  return read_json(json)["weights"]["count"].get<std::uint64_t>();
}
}  // namespace

TEST_F(LearningCorruptModel, WeightsFileOfTheWrongVersionOrKindIsNamed) {
  const auto count = weight_count(json_path);
  patch_weights_header(bin_path, "DTLWGT01", 2, count);
  expect_rejected(json_path, Reason::wrong_version, bin_path,
                  "weights file version 2 is not supported");
  patch_weights_header(bin_path, "PK\x03\x04zip!", 1, count);
  expect_rejected(json_path, Reason::wrong_format, bin_path, "bad magic");
  patch_weights_header(bin_path, "DTLWGT01", 1, count + 1);
  expect_rejected(json_path, Reason::shape_mismatch, bin_path,
                  "weights file holds " + std::to_string(count + 1));
}

TEST_F(LearningCorruptModel, WeightsFileShorterThanItsHeaderOrWithTrailingBytes) {
  auto bytes = read_bytes(bin_path);
  write_bytes(bin_path, {bytes.begin(), bytes.begin() + 10});
  expect_rejected(json_path, Reason::truncated_weights, bin_path, "shorter than its header");
  write_bytes(bin_path, {});
  expect_rejected(json_path, Reason::truncated_weights, bin_path, "shorter than its header");
  bytes.insert(bytes.end(), {'x', 'y', 'z', 'w'});
  write_bytes(bin_path, bytes);
  expect_rejected(json_path, Reason::shape_mismatch, bin_path, "trailing bytes");
}

TEST_F(LearningCorruptModel, EmptyTruncatedAndDirectoryHeadersAreNamed) {
  const std::string text = read_json(json_path).dump(2);
  { std::ofstream(json_path) << ""; }
  expect_rejected(json_path, Reason::malformed_json, json_path, "not valid JSON");
  { std::ofstream(json_path) << text.substr(0, text.size() / 2); }
  expect_rejected(json_path, Reason::malformed_json, json_path, "not valid JSON");
  { std::ofstream(json_path) << "[1, 2]"; }
  expect_rejected(json_path, Reason::malformed_json, json_path, "not a JSON object");
  fs::create_directories(dir / "dir.json");
  expect_rejected(dir / "dir.json", Reason::cannot_open, dir / "dir.json", "is a directory");
  { std::ofstream(json_path) << text; }
  fs::remove(bin_path);
  fs::create_directories(bin_path);
  expect_rejected(json_path, Reason::weights_missing, bin_path, "not a regular file");
}

TEST_F(LearningCorruptModel, OutOfRangeArchitectureIsRefusedBeforeNarrowing) {
  auto j = read_json(json_path);
  j["architecture"]["hidden_layers"] =
      (1LL << 32) + 2;  // narrowed to int this was 2, the real value
  write_json(json_path, j);
  expect_rejected(json_path, Reason::bad_value, json_path, "hidden_layers (at most 10000)");
}

TEST_F(LearningCorruptModel, NumberTooLargeForADoubleIsMalformedJson) {
  // The loader caught only json::parse_error; a number beyond double throws out_of_range (found by
  // fuzz/json_config in the config loader, which parses the same way).
  std::string text = read_json(json_path).dump(2);
  text.replace(text.find("\"seed\": 7"), 9, "\"seed\": 1e400");
  { std::ofstream(json_path) << text; }
  expect_rejected(json_path, Reason::malformed_json, json_path, "number overflow");
}
