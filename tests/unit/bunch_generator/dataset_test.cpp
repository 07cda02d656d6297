// `bunch-generator dataset` train/test rows hold what perception measures on the saved frame with
// the sonar's range (the sensor-fusion path), and the debug pictures are written. (The file format
// against the mapper's reader: dataset_format_test.cpp, a separate binary because
// datethin::learning is built with other Eigen flags than the bunch and vision libraries.)
#include "dataset_command.hpp"
#include "dataset_files.hpp"

#include "datethin/bunch/dataset.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "datethin/vision/perception.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace db = datethin::bunch;
namespace dv = datethin::vision;
namespace gen = datethin::generator;
using datethin::generator::test_files::lines_of;
using datethin::generator::test_files::read_text;

namespace {

gen::PerceptionDatasetConfig small_config(const std::filesystem::path& dir, db::Whorl whorl,
                                          db::Epoch epoch) {
  gen::PerceptionDatasetConfig c;
  c.whorl = whorl;
  c.epoch = epoch;
  c.train_count = 4;
  c.test_count = 2;
  c.seed = 31;
  c.out_dir = dir;
  c.threads = 2;
  c.camera = db::PinholeCamera{}.resized(640, 480);
  return c;
}

// Cells of a CSV file by column name, as text.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

Table read_table(const std::filesystem::path& path) {
  Table t;
  const auto lines = lines_of(read_text(path));
  if (lines.empty()) return t;
  t.header = split(lines[0]);
  for (std::size_t i = 1; i < lines.size(); ++i) t.rows.push_back(split(lines[i]));
  return t;
}

double column(const Table& t, std::size_t row, const std::string& name) {
  const auto it = std::find(t.header.begin(), t.header.end(), name);
  if (it == t.header.end()) throw std::runtime_error("no column " + name);
  return std::stod(t.rows.at(row).at(static_cast<std::size_t>(it - t.header.begin())));
}

}  // namespace

class Dataset : public datethin::test_support::TempDirTest {};

TEST_F(Dataset, TaskParametersAreWhatPerceptionMeasuresOnTheSavedFrame) {
  const std::filesystem::path& dir = temp_dir_.path();
  auto config = small_config(dir, db::Whorl::first, db::Epoch::second);
  config.train_count = 2;
  config.test_count = 1;
  config.images = true;
  config.debug_images = true;
  config.clutter = true;
  const auto summary = gen::write_perception_dataset(config);
  EXPECT_EQ(summary.images, 6);
  const Table table = read_table(summary.train_csv);
  ASSERT_EQ(table.rows.size(), 2U);
  EXPECT_EQ(read_table(summary.test_csv).rows.size(), 1U);
  for (std::size_t r = 0; r < 2; ++r) {
    char name[32];
    std::snprintf(name, sizeof name, "bunch_%06d.png", static_cast<int>(r + 1));
    const cv::Mat frame = cv::imread((dir / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(frame.empty()) << name;
    ASSERT_EQ(frame.cols, 640);
    std::snprintf(name, sizeof name, "debug_%06d.png", static_cast<int>(r + 1));
    const cv::Mat debug = cv::imread((dir / name).string(), cv::IMREAD_COLOR);
    ASSERT_EQ(debug.size(), frame.size()) << name;
    EXPECT_GT(cv::norm(debug, frame, cv::NORM_L1), 0.0)
        << "the debug picture has the result drawn on it";

    dv::PerceptionInput in;
    in.bgr = frame;
    in.intrinsics = {
        config.camera.fx_px, config.camera.fy_px, config.camera.cx_px, config.camera.cy_px, {}};
    in.base_T_camera = config.camera.base_T_camera;
    in.range =
        dv::RangeMeasurement{.range_m = column(table, r, "range_m"),
                             .sensor_position_base_m = config.camera.base_T_camera.translation()};
    in.whorl = static_cast<int>(config.whorl);
    in.epoch = static_cast<int>(config.epoch);
    const dv::PerceptionResult result = dv::perceive(in);
    ASSERT_TRUE(result.found);
    // 17 significant digits read back to the same double.
    EXPECT_EQ(result.spikelet_length_cm, column(table, r, "LS"));
    EXPECT_EQ(result.spikelet_width_cm, column(table, r, "WS"));
    EXPECT_EQ(result.spikelet_angle_deg, column(table, r, "AS"));
    EXPECT_EQ(result.first_fruitlet_distance_cm, column(table, r, "FD"));
    EXPECT_EQ(result.bundling_point_px.x(), column(table, r, "bundling_point_u_px"));
    EXPECT_EQ(result.quality_flags, column(table, r, "quality_flags"));
    EXPECT_GT(result.spikelet_length_cm, 5.0);
  }
}
