#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "datethin/learning/dataset.hpp"
#include "datethin/learning/metrics.hpp"
#include "datethin/learning/normalization.hpp"
#include "test_support.hpp"

namespace dl = datethin::learning;

TEST(LearningMetrics, MatchHandComputedValues) {
  Eigen::VectorXf truth(3), estimate(3);
  truth << 10.0F, 20.0F, 40.0F;
  estimate << 11.0F, 18.0F, 40.0F;
  EXPECT_DOUBLE_EQ(dl::mean_absolute_error(truth, estimate), 1.0);  // (1 + 2 + 0) / 3
  EXPECT_NEAR(dl::mean_scaled_absolute_error(truth, estimate), 0.2 / 3.0,
              1e-12);  // (0.1 + 0.1 + 0) / 3
  Eigen::VectorXf zero(1), one(1);
  zero << 0.0F;
  one << 1.0F;
  EXPECT_THROW((void)dl::mean_scaled_absolute_error(zero, one), std::domain_error);
}

TEST(LearningMetrics, EvaluateReportsTheTrivialPredictorBesideTheModel) {
  Eigen::MatrixXf truth(3, 2), estimate(3, 2);
  truth << 10, 5, 20, -5, 40, 10;
  estimate << 11, 6, 18, -5, 40, 7;
  Eigen::RowVectorXf mean(2);
  mean << 20.0F, 0.0F;
  const auto r = dl::evaluate(truth, estimate, mean, {"L", "AS"}, {"cm", "deg"});
  ASSERT_EQ(r.outputs.size(), 2U);
  EXPECT_EQ(r.outputs[0].measure, dl::ErrorMeasure::msae);
  EXPECT_NEAR(r.outputs[0].model, 0.2 / 3.0, 1e-9);
  EXPECT_NEAR(r.outputs[0].trivial, (1.0 + 0.0 + 0.5) / 3.0, 1e-9);  // |10-20|/10, 0, |40-20|/40
  EXPECT_EQ(r.outputs[1].measure, dl::ErrorMeasure::mae);
  EXPECT_NEAR(r.outputs[1].model, (1.0 + 0.0 + 3.0) / 3.0, 1e-9);
  EXPECT_NEAR(r.outputs[1].trivial, (5.0 + 5.0 + 10.0) / 3.0, 1e-9);
  const auto j = r.to_json();
  EXPECT_NEAR(j["msae_L"].get<double>(), 0.2 / 3.0, 1e-9);
  EXPECT_NEAR(j["trivial_mae_AS"].get<double>(), 20.0 / 3.0, 1e-9);
  EXPECT_EQ(j["samples"], 3);
}

TEST(LearningMinMaxScaler, MapsTrainingRangeToUnitIntervalAndInverts) {
  Eigen::MatrixXf x(3, 2);
  x << 1, 7, 3, 7, 5, 7;  // second column constant
  const auto s = dl::MinMaxScaler::fit(x);
  const Eigen::MatrixXf t = s.transform(x);
  EXPECT_FLOAT_EQ(t(0, 0), 0.0F);
  EXPECT_FLOAT_EQ(t(1, 0), 0.5F);
  EXPECT_FLOAT_EQ(t(2, 0), 1.0F);
  EXPECT_FLOAT_EQ(t(1, 1), 0.0F);  // constant column: no division by zero
  EXPECT_TRUE(s.inverse_transform(t).isApprox(x));
}

TEST(LearningCsv, SelectsColumnsByNameInAnyOrder) {
  const auto dir = dl::test::temp_dir("csv_ok");
  {
    std::ofstream f(dir / "d.csv");
    f << "# comment\nFL,LS,WS,AS,L\n100,50,20,-5,30.5\n\n120, 55 ,22,3,31\n";
  }
  const auto d = dl::read_dataset(dir / "d.csv", {"AS", "FL"}, {"L"});
  ASSERT_EQ(d.size(), 2);
  EXPECT_EQ(d.inputs(0, 0), -5.0F);
  EXPECT_EQ(d.inputs(1, 1), 120.0F);
  EXPECT_EQ(d.outputs(1, 0), 31.0F);
  dl::write_dataset_csv(d, dir / "out.csv");
  const auto back = dl::read_dataset(dir / "out.csv", {"AS", "FL"}, {"L"});
  EXPECT_EQ(back.inputs, d.inputs);
  EXPECT_EQ(back.outputs, d.outputs);
  EXPECT_EQ(dl::split_names("FL, LS,WS"), (std::vector<std::string>{"FL", "LS", "WS"}));
}

TEST(LearningCsv, ErrorsNameFileLineAndColumn) {
  const auto dir = dl::test::temp_dir("csv_bad");
  const auto expect_error = [&](const std::string& content, const std::string& words) {
    { std::ofstream(dir / "bad.csv") << content; }
    try {
      (void)dl::read_dataset(dir / "bad.csv", {"FL"}, {"L"});
      ADD_FAILURE() << "accepted: " << content;
    } catch (const dl::DatasetError& e) {
      const std::string what = e.what();
      EXPECT_THAT(what, testing::HasSubstr("bad.csv"));
      EXPECT_THAT(what, testing::HasSubstr(words));
    }
  };
  expect_error("FL,L\n1,2\n3,abc\n", ":3: column 2 ('L'): 'abc'");
  expect_error("FL,L\n1,2,3\n", ":2: expected 2 cells, found 3");
  expect_error("FL,L\n1,nan\n", "not a finite number");
  expect_error("FL,X\n1,2\n", "no column 'L'");
  expect_error("FL,L\n", "no data rows");
  expect_error("", "empty file");
  expect_error("FL,FL\n1,2\n", "repeats column 'FL'");
  EXPECT_THROW((void)dl::read_dataset(dir / "none.csv", {"FL"}, {"L"}), dl::DatasetError);
}
