// The multi-threaded dataset writer: its own binary, labelled `tsan` as well as `unit`, so
// scripts/test-tsan.sh runs it under ThreadSanitizer without the rest of the bunch tests.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "datethin/test_support/temp_dir.hpp"

#include <gtest/gtest.h>

#include "datethin/bunch/dataset.hpp"

namespace db = datethin::bunch;

namespace {
std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(Dataset, CsvIsWellFormedAndIndependentOfThreadCount) {
  const datethin::test_support::TempDir temp("bunch-dataset-test");
  const std::filesystem::path& root = temp.path();
  db::DatasetConfig config;
  config.whorl = db::Whorl::second;
  config.epoch = db::Epoch::third;
  config.count = 24;
  config.seed = 5;
  config.out_dir = root / "one";
  config.threads = 1;
  int calls = 0;
  int last = 0;
  const auto summary = db::write_dataset(config, [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 24);
    EXPECT_GT(done, last);
    last = done;
  });
  EXPECT_EQ(summary.bunches, 24);
  EXPECT_EQ(calls, 24);
  config.out_dir = root / "two";
  config.threads = 2;
  (void)db::write_dataset(config);
  const std::string one = read(root / "one" / "bunches.csv");
  EXPECT_EQ(one, read(root / "two" / "bunches.csv"));

  std::istringstream lines(one);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, db::csv_header());
  const auto columns = std::count(line.begin(), line.end(), ',') + 1;
  EXPECT_EQ(columns, 33);
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ',') + 1, columns);
    const std::string prefix =
        std::to_string(rows) + "," +
        std::to_string(db::bunch_seed(5, static_cast<std::uint64_t>(rows - 1))) + ",2,3,";
    EXPECT_EQ(line.rfind(prefix, 0), 0U) << line;
  }
  EXPECT_EQ(rows, 24);

  // Images: one PNG per bunch.
  config.out_dir = root / "images";
  config.count = 3;
  config.images = db::ImageMode::cluttered;
  config.camera = db::PinholeCamera{}.resized(320, 240);
  const auto with_images = db::write_dataset(config);
  EXPECT_EQ(with_images.images, 3);
  EXPECT_TRUE(std::filesystem::exists(root / "images" / "bunch_000003.png"));
}
