// `bunch-generator dataset` (run_dataset, no process): DIR/train.csv and DIR/test.csv are well
// formed for every combination and read by the mapper's CSV reader as `--inputs FL,LS,WS,AS
// --outputs L`; the same seed gives the same bytes whatever the thread count, another seed other
// bytes; the test bunches are not train bunches. A binary of its own: datethin::learning is built
// with AVX2 Eigen, so no Eigen object may cross into the bunch or vision libraries here (only
// options and text do).
#include "dataset_command.hpp"
#include "dataset_files.hpp"
#include "generator_config.hpp"

#include "datethin/learning/dataset.hpp"
#include "datethin/test_support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace dl = datethin::learning;
namespace gen = datethin::generator;
using datethin::generator::test_files::read_text;
using datethin::test_support::TempDir;

namespace {

gen::DatasetOptions small_options(const std::filesystem::path& dir, int whorl, int epoch) {
  gen::DatasetOptions o;
  o.whorl = whorl;
  o.epoch = epoch;
  o.train = 4;
  o.test = 2;
  o.seed = 31;
  o.out_dir = dir.string();
  o.threads = 2;
  o.width_px = 640;
  o.height_px = 480;
  return o;
}

int run(const gen::DatasetOptions& options, std::string* log = nullptr) {
  std::ostringstream err;
  const int code = gen::run_dataset(options, gen::config_schema().defaults(), err);
  if (log != nullptr) *log = err.str();
  return code;
}

double cell(const dl::CsvTable& t, Eigen::Index row, const std::string& name) {
  return t.values(row, t.column_index(name));
}

}  // namespace

class DatasetFormatAllNine : public ::testing::TestWithParam<int> {
 protected:
  void TearDown() override { temp_dir_.keep_if_failed(); }
  TempDir temp_dir_;
};

TEST_P(DatasetFormatAllNine, TrainAndTestAreReadByTheMapperWithTheThesisColumns) {
  const int whorl = GetParam() / 3 + 1;
  const int epoch = GetParam() % 3 + 1;
  const std::filesystem::path& dir = temp_dir_.path();
  std::string log;
  ASSERT_EQ(run(small_options(dir, whorl, epoch), &log), 0) << log;
  EXPECT_THAT(log, testing::HasSubstr("100%")) << log;
  EXPECT_THAT(log, testing::HasSubstr("4 train + 2 test rows (0 flagged, 0 without a bunch found)"))
      << log;

  std::set<std::string> train_seeds;
  for (const auto& [name, rows, first_id] :
       {std::tuple{"train.csv", 4, 1}, std::tuple{"test.csv", 2, 5}}) {
    const auto path = dir / name;
    // `datethin-learn train --data DIR/train.csv --inputs FL,LS,WS,AS --outputs L`
    const dl::Dataset data =
        dl::read_dataset(path, dl::split_names("FL,LS,WS,AS"), dl::split_names("L"));
    ASSERT_EQ(data.size(), rows) << path;
    const dl::CsvTable t = dl::read_csv(path);
    EXPECT_EQ(t.columns.front(), "bunch_id");
    for (Eigen::Index r = 0; r < rows; ++r) {
      EXPECT_EQ(cell(t, r, "bunch_id"), static_cast<float>(first_id + r));
      EXPECT_EQ(cell(t, r, "whorl"), static_cast<float>(whorl));
      EXPECT_EQ(cell(t, r, "epoch"), static_cast<float>(epoch));
      const double load = cell(t, r, "fruitlet_load");
      const double fl = data.inputs(r, 0);
      EXPECT_GT(load, 0.0);
      EXPECT_LE(std::abs(fl - load), 0.10 * load + 0.01) << "FL is the sonar's estimate, +-10 %";
      EXPECT_NE(fl, load) << "FL carries the sonar's error";
      const double ls = data.inputs(r, 1);
      const double ws = data.inputs(r, 2);
      const double as = data.inputs(r, 3);
      EXPECT_GT(ws, 1.0);
      EXPECT_GT(ls, 1.0);  // along the axis: shorter than WS on some wide 3rd-epoch bunches
      EXPECT_LT(ls, 200.0);
      EXPECT_GT(as, -90.0);
      EXPECT_LE(as, 90.0);
      // The exact reference beside each perceived value (DESIGN 4.3), and FD between them.
      EXPECT_NEAR(ls, cell(t, r, "true_LS"), 0.05 * cell(t, r, "true_LS"));
      EXPECT_NEAR(ws, cell(t, r, "true_WS"), 0.05 * cell(t, r, "true_WS"));
      EXPECT_NEAR(as, cell(t, r, "true_AS"), 10.0);
      const double fd = cell(t, r, "FD");
      EXPECT_GT(fd, 0.0);
      EXPECT_LT(fd, ls);
      EXPECT_NEAR(fd, cell(t, r, "true_FD"), 5.0);
      EXPECT_EQ(cell(t, r, "true_FD"), cell(t, r, "first_fruitlet_distance_cm"));
      EXPECT_EQ(data.outputs(r, 0), cell(t, r, "remaining_length_cm"))
          << "L is the true remaining length";
      EXPECT_GT(data.outputs(r, 0), 0.0);
      EXPECT_EQ(cell(t, r, "quality_flags"), 0.0F);
      EXPECT_NEAR(cell(t, r, "range_m"), 1.6, 0.5);
    }
    // Seeds as text (a 64-bit seed does not fit a float).
    std::istringstream lines(read_text(path));
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line)) {
      const auto first = line.find(',');
      const std::string seed = line.substr(first + 1, line.find(',', first + 1) - first - 1);
      if (first_id == 1) {
        train_seeds.insert(seed);
      } else {
        EXPECT_FALSE(train_seeds.contains(seed))
            << "test bunch seed " << seed << " is a train bunch's";
      }
    }
  }
  EXPECT_EQ(train_seeds.size(), 4U);
}

INSTANTIATE_TEST_SUITE_P(Combinations, DatasetFormatAllNine, ::testing::Range(0, 9));

class DatasetFormat : public datethin::test_support::TempDirTest {};

TEST_F(DatasetFormat, SameSeedSameBytesWhateverTheThreadCountAnotherSeedDiffers) {
  std::vector<std::string> files;
  for (const auto& [threads, seed] :
       {std::pair{1, 31ULL}, std::pair{2, 31ULL}, std::pair{2, 32ULL}}) {
    const std::filesystem::path dir =
        temp_dir_ / ("threads-" + std::to_string(threads) + "-seed-" + std::to_string(seed));
    auto options = small_options(dir, 2, 3);
    options.threads = threads;
    options.seed = seed;
    options.clutter = true;
    ASSERT_EQ(run(options), 0);
    files.push_back(read_text(dir / "train.csv") + read_text(dir / "test.csv"));
  }
  EXPECT_EQ(files[0], files[1]);
  EXPECT_NE(files[0], files[2]);
}

TEST_F(DatasetFormat, CountWritesOnlyTheGroundTruthAndEmptySplitsAreRefused) {
  const std::filesystem::path& dir = temp_dir_.path();
  auto options = small_options(dir, 1, 1);
  options.count = 3;
  ASSERT_EQ(run(options), 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "bunches.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "train.csv"));
  options.clutter = true;  // clutter only means something for the PNGs there
  std::string log;
  EXPECT_EQ(run(options, &log), 2);
  EXPECT_THAT(log, testing::HasSubstr("--images")) << log;
  options = small_options(dir, 1, 1);
  options.train = 0;
  options.test = 0;
  EXPECT_EQ(run(options, &log), 2);
  EXPECT_THAT(log, testing::HasSubstr("--train")) << log;
}
