#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "datethin/learning/complexity.hpp"
#include "datethin/learning/plot.hpp"
#include "test_support.hpp"

namespace dl = datethin::learning;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// Five thinning-like parameters with some structure.
Eigen::MatrixXf thinning_like_tuples() {
  dl::Rng rng(4);
  const Eigen::Index n = 300;
  Eigen::MatrixXf x(n, 5);
  for (Eigen::Index i = 0; i < n; ++i) {
    const float a = rng.uniform_float(), b = rng.uniform_float(), c = rng.uniform_float();
    x.row(i) << 60.0F + 40.0F * a, 30.0F + 10.0F * b + 5.0F * a, 10.0F + 4.0F * c,
        -30.0F + 60.0F * rng.uniform_float(), 25.0F + 8.0F * a + 2.0F * b;
  }
  return x;
}

}  // namespace

TEST(LearningPlot, WritesDataAndAScriptPerFigureThatNameFilesRelativeToTheFolder) {
  const auto dir = dl::test::temp_dir("plot_scripts");
  const auto pca = dl::principal_components(thinning_like_tuples(), {"FL", "LS", "WS", "AS", "L"});
  const auto variance = dl::write_variance_plot(pca, dir);
  EXPECT_EQ(variance.data, dir / "pca_variance.dat");
  EXPECT_EQ(variance.script, dir / "pca_variance.gp");
  EXPECT_EQ(variance.png, dir / "pca_variance.png");
  const std::string script = slurp(variance.script);
  EXPECT_THAT(script, testing::HasSubstr("set output 'pca_variance.png'"));
  EXPECT_THAT(script, testing::HasSubstr("'pca_variance.dat'"));
  EXPECT_THAT(script, testing::Not(testing::HasSubstr(dir.string())))
      << "scripts must not name absolute paths: " << script;
  // One data row per component, the cumulative share ends at 1.
  std::ifstream data(variance.data);
  std::string line;
  std::getline(data, line);
  EXPECT_EQ(line.rfind("#", 0), 0U);
  int rows = 0;
  double last_cumulative = 0.0;
  for (int k; data >> k;) {
    double v, r;
    data >> v >> r >> last_cumulative;
    ++rows;
  }
  EXPECT_EQ(rows, 5);
  EXPECT_NEAR(last_cumulative, 1.0, 1e-6);

  const auto loadings = dl::write_loadings_plot(pca, dir, "loadings", 3, "a title with 'quotes'");
  const std::string loadings_data = slurp(loadings.data);
  EXPECT_EQ(loadings_data.rfind("component \"FL\" \"LS\" \"WS\" \"AS\" \"L\"\n", 0), 0U)
      << loadings_data;
  EXPECT_EQ(std::count(loadings_data.begin(), loadings_data.end(), '\n'),
            4);  // header + 3 components
  EXPECT_THAT(slurp(loadings.script), testing::HasSubstr("set title 'a title with ''quotes'''"));

  EXPECT_THROW(
      (void)dl::write_scatter3d_plot(Eigen::MatrixXd(3, 2), dir, "bad", "x", {"a", "b", "c"}),
      std::invalid_argument);
  EXPECT_THROW((void)dl::write_variance_plot(pca, dir, "sub/dir"), std::invalid_argument);
}

TEST(LearningPlot, GnuplotRendersTheComplexityFiguresAsValidPngs) {
  if (!dl::find_gnuplot())
    GTEST_SKIP() << "gnuplot is not on PATH (deploy/install-deps.sh installs gnuplot-nox)";
  const auto dir = dl::test::temp_dir("plots");
  const Eigen::MatrixXf x = thinning_like_tuples();
  const auto pca = dl::principal_components(x, {"FL", "LS", "WS", "AS", "L"});
  const auto lle = dl::locally_linear_embedding(x);
  const std::vector<dl::PlotFiles> plots = {
      dl::write_variance_plot(pca, dir), dl::write_loadings_plot(pca, dir),
      dl::write_scatter3d_plot(pca.scores.leftCols(3), dir, "pca3d", "PCA: top 3 components",
                               {"PC1", "PC2", "PC3"}),
      dl::write_scatter3d_plot(lle.embedding, dir, "lle3d", "LLE: 3-D embedding",
                               {"LLE1", "LLE2", "LLE3"})};
  for (const auto& p : plots) {
    fs::remove(p.png);
    ASSERT_NO_THROW(dl::render_plot(p)) << p.script;
    const std::string bytes = slurp(p.png);
    ASSERT_GE(bytes.size(), 8U) << p.png;
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << p.png;
    const cv::Mat img = cv::imread(p.png.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << p.png << " does not decode";
    EXPECT_GE(img.cols, 1000) << p.png;
    EXPECT_GE(img.rows, 700) << p.png;
    // Something was drawn: a white page with some dark ink (axes, text) and some colour (data).
    int ink = 0, colour = 0;
    for (int r = 0; r < img.rows; ++r) {
      for (int c = 0; c < img.cols; ++c) {
        const cv::Vec3b px = img.at<cv::Vec3b>(r, c);
        if (px[0] + px[1] + px[2] < 3 * 128) ++ink;
        if (std::abs(int(px[0]) - int(px[2])) > 60) ++colour;
      }
    }
    const double pixels = double(img.rows) * img.cols;
    EXPECT_GT(ink / pixels, 0.002) << p.png;
    EXPECT_LT(ink / pixels, 0.5) << p.png;
    EXPECT_GT(colour / pixels, 0.001) << p.png << " has no coloured data";
  }
}

TEST(LearningPlot, AFailingScriptNamesItselfAndCarriesGnuplotsMessage) {
  if (!dl::find_gnuplot())
    GTEST_SKIP() << "gnuplot is not on PATH (deploy/install-deps.sh installs gnuplot-nox)";
  const auto dir = dl::test::temp_dir("plot_error");
  const dl::PlotFiles broken{dir / "broken.dat", dir / "broken.gp", dir / "broken.png"};
  std::ofstream(broken.script)
      << "set terminal pngcairo\nset output 'broken.png'\nplot 'no_such_file.dat'\n";
  try {
    dl::render_plot(broken);
    FAIL() << "expected a PlotError";
  } catch (const dl::PlotError& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, testing::HasSubstr("broken.gp"));
    EXPECT_THAT(what, testing::HasSubstr("no_such_file.dat"));
  }
}
