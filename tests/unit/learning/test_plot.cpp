#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "datethin/learning/complexity.hpp"
#include "datethin/learning/plot.hpp"
#include "test_support.hpp"

namespace dl = datethin::learning;

TEST(LearningPlot, WritesTheComplexityFiguresAsReadablePngs) {
  const auto dir = dl::test::temp_dir("plots");
  // Five thinning-like parameters with some structure.
  dl::Rng rng(4);
  const Eigen::Index n = 300;
  Eigen::MatrixXf x(n, 5);
  for (Eigen::Index i = 0; i < n; ++i) {
    const float a = rng.uniform_float(), b = rng.uniform_float(), c = rng.uniform_float();
    x.row(i) << 60.0F + 40.0F * a, 30.0F + 10.0F * b + 5.0F * a, 10.0F + 4.0F * c, -30.0F + 60.0F * rng.uniform_float(),
        25.0F + 8.0F * a + 2.0F * b;
  }
  const auto pca = dl::principal_components(x, {"FL", "LS", "WS", "AS", "L"});
  dl::write_variance_plot(pca, dir / "variance.png");
  dl::write_loadings_plot(pca, dir / "loadings.png", 5);
  dl::write_scatter3d_plot(pca.scores.leftCols(3), dir / "pca3d.png", "PCA: top 3 components", {"PC1", "PC2", "PC3"});
  const auto lle = dl::locally_linear_embedding(x);
  dl::write_scatter3d_plot(lle.embedding, dir / "lle3d.png", "LLE: 3-D embedding", {"LLE1", "LLE2", "LLE3"});
  for (const char* name : {"variance.png", "loadings.png", "pca3d.png", "lle3d.png"}) {
    const cv::Mat img = cv::imread((dir / name).string());
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_GE(img.cols, 800);
    // Something was drawn: a fair share of non-white pixels.
    cv::Mat grey;
    img.convertTo(grey, CV_32F);
    EXPECT_LT(cv::mean(img)[0], 250.0) << name;
  }
  EXPECT_THROW(dl::write_scatter3d_plot(Eigen::MatrixXd(3, 2), dir / "bad.png", "x", {"a", "b", "c"}), std::invalid_argument);
}
