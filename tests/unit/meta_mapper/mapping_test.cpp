// The meta-mapper's pure logic: goal geometry from a known camera pose, the revision filter, the
// checks on task parameters and the model registry (bad files named, duplicates refused).
#include "mapping.hpp"
#include "test_models.hpp"

#include "datethin/runtime/validate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

using namespace datethin;
using namespace datethin::mapper;
namespace dl = datethin::learning;
using namespace datethin::mapper::test_models;

namespace {

// A five-input thinning model with L = FD cm: FL, LS, WS, AS, FD with FD trained on 0..50 and L
// on 0..50, the hidden unit passing FD through.
dl::Model first_fruitlet_distance_model() {
  dl::MlpRegressor r;
  r.input_scaler.min = Eigen::RowVectorXf(5);
  r.input_scaler.min << 0, 0, 0, -90, 0;
  r.input_scaler.max = Eigen::RowVectorXf(5);
  r.input_scaler.max << 100, 100, 50, 90, 50;
  r.output_scaler.min = Eigen::RowVectorXf::Constant(1, 0.0F);
  r.output_scaler.max = Eigen::RowVectorXf::Constant(1, 50.0F);
  r.network = dl::Mlp(dl::MlpArchitecture{5, 1, 1, 1}, dl::AlignedFloats{0, 0, 0, 0, 1, 0, 1, 0});
  dl::ModelHeader h;
  h.task = "thinning";
  h.whorl = 1;
  h.epoch = 1;
  h.inputs = {{"FL", "count"}, {"LS", "cm"}, {"WS", "cm"}, {"AS", "deg"}, {"FD", "cm"}};
  h.outputs = {{"L", "cm"}};
  h.command = "unit test";
  h.training.samples = 10;
  h.training.output_mean = Eigen::RowVectorXf::Constant(1, 21.5F);
  for (const auto& n : {"FL", "LS", "WS", "AS", "FD", "L"})
    h.training.columns.push_back({n, 0, 1, 0, 1});
  return dl::Model(h, r);
}

ThinningInput task(double fl = 60) {
  ThinningInput in;
  in.whorl = 1;
  in.epoch = 1;
  in.fruitlet_load = fl;
  in.spikelet_length_cm = 40;
  in.spikelet_width_cm = 20;
  in.spikelet_angle_deg = 30;
  in.first_fruitlet_distance_cm = 12;
  in.bundling_point_m = {1.2, 0.1, 1.6};
  in.camera_orientation = camera_facing_plus_x();
  return in;
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::path(DATETHIN_TEST_TMP) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(MetaMapperGeometry, VerticalSpikeletsHangAlongImageDown) {
  const Eigen::Vector3d d = cut_direction(0.0, camera_facing_plus_x());
  EXPECT_NEAR(d.x(), 0.0, 1e-12);
  EXPECT_NEAR(d.y(), 0.0, 1e-12);
  EXPECT_NEAR(d.z(), -1.0, 1e-12);  // image down is base -z for this camera
}

TEST(MetaMapperGeometry, PositiveAngleLeansTheLowerEndToTheImageLeft) {
  // AS = 30 deg: upper end to the image right (base -y), so the hanging end goes to base +y.
  const Eigen::Vector3d d = cut_direction(30.0, camera_facing_plus_x());
  EXPECT_NEAR(d.x(), 0.0, 1e-12);
  EXPECT_NEAR(d.y(), 0.5, 1e-12);
  EXPECT_NEAR(d.z(), -std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_NEAR(d.norm(), 1.0, 1e-12);
  // Identity camera: camera frame = base frame, d = (-sin AS, cos AS, 0).
  const Eigen::Vector3d e = cut_direction(-45.0, Eigen::Quaterniond::Identity());
  EXPECT_NEAR(e.x(), std::sin(std::numbers::pi / 4), 1e-12);
  EXPECT_NEAR(e.y(), std::cos(std::numbers::pi / 4), 1e-12);
  EXPECT_NEAR(e.z(), 0.0, 1e-12);
}

TEST(MetaMapperGeometry, DirectionLiesInTheFrontalPlane) {
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())) *
      camera_facing_plus_x();
  const Eigen::Vector3d optical_axis = q * Eigen::Vector3d::UnitZ();
  for (double as : {-89.0, -30.0, 0.0, 12.5, 90.0}) {
    const Eigen::Vector3d d = cut_direction(as, q);
    EXPECT_NEAR(d.dot(optical_axis), 0.0, 1e-12) << as;
    EXPECT_NEAR(d.norm(), 1.0, 1e-12) << as;
  }
}

TEST(MetaMapperGeometry, GoalIsBundlingPointPlusLengthInMetres) {
  const Eigen::Vector3d g = thinning_goal({1.0, 2.0, 3.0}, 25.0, {0.0, 0.6, -0.8});
  EXPECT_NEAR(g.x(), 1.0, 1e-12);
  EXPECT_NEAR(g.y(), 2.15, 1e-12);
  EXPECT_NEAR(g.z(), 2.8, 1e-12);
}

TEST(MetaMapperMapping, ThinningGivesModelLengthAndGoal) {
  const auto reg = registry_with(half_fruitlet_load_model());
  const auto m = map_thinning(task(60), reg, {});
  ASSERT_TRUE(m.ok()) << m.refusal().reason();
  EXPECT_NEAR(m->remaining_length_cm, 30.0, 1e-4);
  EXPECT_EQ(m->model_id, "thinning_w1_e1.json");
  EXPECT_TRUE(m->in_domain);
  const Eigen::Vector3d expected =
      Eigen::Vector3d(1.2, 0.1, 1.6) + 0.30 * Eigen::Vector3d(0, 0.5, -std::sqrt(3.0) / 2);
  EXPECT_NEAR((m->goal_m - expected).norm(), 0.0, 1e-6);
}

TEST(MetaMapperMapping, OutsideTheTrainingRangesIsFlaggedNotRefused) {
  const auto reg = registry_with(half_fruitlet_load_model());
  const auto m = map_thinning(task(150), reg, {});
  ASSERT_TRUE(m.ok()) << m.refusal().reason();
  EXPECT_FALSE(m->in_domain);
  ASSERT_EQ(m->out_of_domain.size(), 1U);
  EXPECT_EQ(m->out_of_domain[0], "FL");
  Settings wide;
  wide.domain_margin = 0.6F;
  EXPECT_TRUE(map_thinning(task(150), reg, wide)->in_domain);
}

TEST(MetaMapperMapping, RefusesBadInputWithReasons) {
  const auto reg = registry_with(half_fruitlet_load_model());
  auto nan = task();
  nan.spikelet_length_cm = std::nan("");
  EXPECT_EQ(map_thinning(nan, reg, {}).refusal().reason(), "spikelet_length_cm is not finite");

  auto flagged = task();
  flagged.quality_flags = 8 | 1;
  EXPECT_EQ(
      map_thinning(flagged, reg, {}).refusal().reason(),
      "quality flags say not to trust the task parameters: QUALITY_CUT_BY_BORDER|QUALITY_NO_SONAR");
  Settings lenient;
  lenient.reject_quality_flags = 16;
  EXPECT_TRUE(map_thinning(flagged, reg, lenient).ok());

  auto other = task();
  other.whorl = 2;
  EXPECT_EQ(map_thinning(other, reg, {}).refusal().reason(),
            "no model for thinning whorl 2 epoch 1");
  auto unknown = task();
  unknown.epoch = 0;
  EXPECT_THAT(map_thinning(unknown, reg, {}).refusal().reason(),
              testing::HasSubstr("whorl/epoch unknown"));

  auto angle = task();
  angle.spikelet_angle_deg = -90.0;
  EXPECT_EQ(map_thinning(angle, reg, {}).refusal().reason(),
            "spikelet_angle_deg = -90 is outside (-90, 90]");
  auto pose = task();
  pose.camera_orientation = Eigen::Quaterniond(2, 0, 0, 0);
  EXPECT_THAT(map_thinning(pose, reg, {}).refusal().reason(),
              testing::HasSubstr("not a unit quaternion"));

  EXPECT_EQ(map_throwing({2.0, 10.0}, reg, {}).refusal().reason(), "no model for throwing");
}

TEST(MetaMapperModels, LoadsADirectoryAndNamesBadFiles) {
  const auto dir = temp_dir("models");
  dl::save_model(half_fruitlet_load_model(1, 1), dir / "thinning_w1_e1.json");
  dl::save_model(half_fruitlet_load_model(1, 2), dir / "thinning_w1_e2.json");
  ModelRegistry good;
  const auto ok = good.load_directory(dir);
  EXPECT_TRUE(ok.errors.empty());
  EXPECT_EQ(good.size(), 2U);
  ASSERT_NE(good.find({"thinning", 1, 2}), nullptr);
  EXPECT_EQ(good.find({"thinning", 1, 2})->model_id, "thinning_w1_e2.json");

  // A truncated weights file and a duplicate (task, whorl, epoch): each named.
  std::filesystem::resize_file(dir / "thinning_w1_e2.weights.bin", 20);
  dl::save_model(half_fruitlet_load_model(1, 1), dir / "z_copy.json");
  ModelRegistry bad;
  const auto report = bad.load_directory(dir);
  ASSERT_EQ(report.errors.size(), 2U);
  EXPECT_THAT(report.errors[0], testing::HasSubstr("thinning_w1_e2.json")) << report.errors[0];
  EXPECT_THAT(report.errors[1], testing::HasSubstr("z_copy.json")) << report.errors[1];
  EXPECT_THAT(report.errors[1], testing::HasSubstr("a second model for thinning whorl 1 epoch 1"));
  EXPECT_EQ(bad.size(), 1U);

  ModelRegistry none;
  EXPECT_EQ(none.load_directory(dir / "missing").errors.size(), 1U);
}

TEST(MetaMapperModels, ModelWithAnInputTheTaskDoesNotProvideIsRefused) {
  auto m = half_fruitlet_load_model();
  m.header().inputs[3].name = "angle";
  try {
    (void)prepare_model(std::move(m), "odd.json");
    FAIL() << "accepted a model with an input the task does not provide";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "odd.json: model input 'angle' is not one the task provides (FL, LS, WS, AS, FD)");
  }
}

TEST(MetaMapperMapping, ThrowingFeedsColumnsByNameWhateverTheirOrder) {
  // Header order alpha, r -> R, h, beta; the network passes r through to all three outputs.
  dl::MlpRegressor r;
  r.input_scaler.min = Eigen::RowVectorXf(2);
  r.input_scaler.min << -30, 1;
  r.input_scaler.max = Eigen::RowVectorXf(2);
  r.input_scaler.max << 30, 3;
  r.output_scaler.min = Eigen::RowVectorXf::Zero(3);
  r.output_scaler.max = Eigen::RowVectorXf(3);
  r.output_scaler.max << 4, 2, 10;  // R, h, beta
  r.network =
      dl::Mlp(dl::MlpArchitecture{2, 3, 1, 1}, dl::AlignedFloats{0, 1, 0, 1, 1, 1, 0, 0, 0});
  dl::ModelHeader h;
  h.task = "throwing";
  h.inputs = {{"alpha", "deg"}, {"r", "m"}};
  h.outputs = {{"R", "m"}, {"h", "m"}, {"beta", "deg"}};
  h.training.output_mean = Eigen::RowVectorXf::Zero(3);
  ModelRegistry reg;
  reg.add(prepare_model(dl::Model(h, r), "throwing.json"));
  Settings s;
  s.throw_duration_s = 5.0;
  const auto m = map_throwing({2.0, 10.0}, reg, s);
  ASSERT_TRUE(m.ok()) << m.refusal().reason();
  EXPECT_NEAR(m->throw_radius_m, 2.0, 1e-5);  // r_norm 0.5 of 0..4
  EXPECT_NEAR(m->throw_height_m, 1.0, 1e-5);
  EXPECT_NEAR(m->throw_angle_deg, 5.0, 1e-5);
  EXPECT_DOUBLE_EQ(m->duration_s, 5.0);
  EXPECT_TRUE(m->in_domain);
  EXPECT_FALSE(map_throwing({5.0, 10.0}, reg, s)->in_domain);
  EXPECT_EQ(map_throwing({std::nan(""), 10.0}, reg, s).refusal().reason(),
            "landing_radius_m is not finite");
}

TEST(MetaMapperModels, TheShippedThinningModelsServeAllNineCombinations) {
  // models/ in the repository (bench/learning/thinning_experiment.sh, docs/learning.md): loadable
  // by the service, one per (whorl, epoch), each better than the trivial predictor on its
  // validation split, and predicting a plausible L for a typical bunch of its training data.
  const std::filesystem::path dir = std::filesystem::path(DATETHIN_SOURCE_DIR) / "models";
  ModelRegistry registry;
  const auto report = registry.load_directory(dir);
  EXPECT_TRUE(report.errors.empty()) << (report.errors.empty() ? "" : report.errors.front());
  EXPECT_EQ(registry.size(), 9U);
  for (int whorl = 1; whorl <= 3; ++whorl) {
    for (int epoch = 1; epoch <= 3; ++epoch) {
      SCOPED_TRACE(::testing::Message() << "whorl " << whorl << " epoch " << epoch);
      const LoadedModel* m = registry.find({"thinning", whorl, epoch});
      ASSERT_NE(m, nullptr);
      EXPECT_EQ(m->model_id,
                "thinning_w" + std::to_string(whorl) + "_e" + std::to_string(epoch) + ".json");
      const auto& h = m->model.header();
      EXPECT_LT(h.metrics.at("msae_L").get<double>(), h.metrics.at("trivial_msae_L").get<double>());
      // The training means of the inputs are a typical bunch; L must land inside the trained range.
      Eigen::RowVectorXf x(static_cast<Eigen::Index>(h.inputs.size()));
      for (std::size_t i = 0; i < h.inputs.size(); ++i)
        x(static_cast<Eigen::Index>(i)) = static_cast<float>(h.training.columns.at(i).mean);
      ASSERT_TRUE(m->model.in_domain(x));
      const auto& l_column = h.training.columns.at(h.inputs.size());
      ASSERT_EQ(l_column.name, "L");
      const float l = m->model.predict(x)(0);
      EXPECT_GT(l, l_column.min);
      EXPECT_LT(l, l_column.max);
    }
  }
}

TEST(MetaMapperModels, ModelListingAnInputTwiceIsRefused) {
  auto m = half_fruitlet_load_model();
  m.header().inputs[3].name = "LS";
  try {
    (void)prepare_model(std::move(m), "twice.json");
    FAIL() << "accepted a model listing LS twice";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "twice.json: model lists input 'LS' twice");
  }
}

TEST(MetaMapperMapping, FiveInputModelIsFedTheFirstFruitletDistance) {
  const auto reg = registry_with(first_fruitlet_distance_model());
  const auto m = map_thinning(task(), reg, {});
  ASSERT_TRUE(m.ok()) << m.refusal().reason();
  EXPECT_NEAR(m->remaining_length_cm, 12.0, 1e-4);
}

TEST(MetaMapperMapping, FixedLengthIsTheModelsTrainingMeanOfL) {
  const auto reg = registry_with(first_fruitlet_distance_model());
  const auto m = map_thinning(task(), reg, {});
  ASSERT_TRUE(m.ok()) << m.refusal().reason();
  EXPECT_DOUBLE_EQ(m->fixed_length_cm, 21.5);
}

TEST(MetaMapperMapping, FiveInputModelRefusesAnUnmeasuredFirstFruitlet) {
  const auto reg = registry_with(first_fruitlet_distance_model());
  auto in = task();
  in.quality_flags = quality::kFirstFruitletUnmeasured;
  EXPECT_EQ(map_thinning(in, reg, {}).refusal().reason(),
            "model thinning_w1_e1.json needs FD and the first fruitlet was not measured "
            "(QUALITY_FIRST_FRUITLET_UNMEASURED)");
}

TEST(MetaMapperMapping, FourInputModelServesATaskWithoutFirstFruitlet) {
  const auto reg = registry_with(half_fruitlet_load_model());
  auto in = task();
  in.quality_flags = quality::kFirstFruitletUnmeasured;
  const auto m = map_thinning(in, reg, {});
  ASSERT_TRUE(m.ok()) << m.refusal().reason();
  EXPECT_NEAR(m->remaining_length_cm, 30.0, 1e-4);
}

TEST(MetaMapperMapping, AxisAboveTheHorizontalIsRefusedWhateverTheModel) {
  const auto reg = registry_with(half_fruitlet_load_model());
  auto in = task();
  in.quality_flags = quality::kAxisAboveHorizontal;
  EXPECT_EQ(map_thinning(in, reg, {}).refusal().reason(),
            "the spikelets' axis points above the horizontal (QUALITY_AXIS_ABOVE_HORIZONTAL)");
}

TEST(MetaMapperMapping, NonFiniteFirstFruitletDistanceIsRefused) {
  const auto reg = registry_with(half_fruitlet_load_model());
  auto in = task();
  in.first_fruitlet_distance_cm = std::nan("");
  EXPECT_EQ(map_thinning(in, reg, {}).refusal().reason(),
            "first_fruitlet_distance_cm is not finite");
}

TEST(MetaMapperMapping, FirstFruitletDistanceOutsideItsPhysicalRangeIsRefused) {
  const auto reg = registry_with(half_fruitlet_load_model());
  auto below = task();
  below.first_fruitlet_distance_cm = -1;
  EXPECT_THAT(map_thinning(below, reg, {}).refusal().reason(),
              ::testing::HasSubstr("first_fruitlet_distance_cm"));
  auto above = task();
  above.first_fruitlet_distance_cm = runtime::limits::kMaxFirstFruitletDistanceCm + 1;
  EXPECT_THAT(map_thinning(above, reg, {}).refusal().reason(),
              ::testing::HasSubstr("first_fruitlet_distance_cm"));
}

TEST(MetaMapperMapping, DescribesTheAxisAndFirstFruitletBits) {
  EXPECT_EQ(
      describe_quality_flags(quality::kFirstFruitletUnmeasured | quality::kAxisAboveHorizontal),
      "QUALITY_FIRST_FRUITLET_UNMEASURED|QUALITY_AXIS_ABOVE_HORIZONTAL");
}
