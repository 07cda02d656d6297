#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>

#include "datethin/learning/complexity.hpp"
#include "datethin/learning/random.hpp"

namespace dl = datethin::learning;

namespace {}  // namespace

TEST(LearningPca, FindsTheKnownComponentsOfCorrelatedData) {
  // p0 = p1 = t (perfectly correlated), p2 = s independent; t, s ~ U(0, 1).
  // Normalised variances are all 1/12: component 1 is (1, 1, 0)/sqrt 2 with 2/3 of the variance,
  // component 2 is (0, 0, 1) with 1/3, component 3 carries nothing.
  dl::Rng rng(1);
  const Eigen::Index n = 4000;
  Eigen::MatrixXf x(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const float t = rng.uniform_float(), s = rng.uniform_float();
    x.row(i) << 10.0F * t + 5.0F, 2.0F * t,
        100.0F * s;  // different units: normalisation equalises them
  }
  x(0, 0) = 5.0F;
  x(0, 1) = 0.0F;
  x(1, 0) = 15.0F;
  x(1, 1) = 2.0F;  // exact extremes of the shared t
  const auto r = dl::principal_components(x, {"a", "b", "c"});
  EXPECT_NEAR(r.explained_variance_ratio(0), 2.0 / 3.0, 0.03);
  EXPECT_NEAR(r.explained_variance_ratio(1), 1.0 / 3.0, 0.03);
  EXPECT_NEAR(r.explained_variance_ratio(2), 0.0, 1e-4);
  EXPECT_NEAR(r.cumulative_variance_ratio(2), 1.0, 1e-12);
  EXPECT_NEAR(r.loadings(0, 0), std::sqrt(0.5), 0.01);
  EXPECT_NEAR(r.loadings(0, 1), std::sqrt(0.5), 0.01);
  EXPECT_NEAR(r.loadings(0, 2), 0.0, 0.05);
  EXPECT_NEAR(std::abs(r.loadings(1, 2)), 1.0, 0.01);
  EXPECT_EQ(r.components_for(0.95), 2);
  EXPECT_EQ(r.scores.rows(), n);
  // Loadings are orthonormal.
  EXPECT_TRUE((r.loadings * r.loadings.transpose()).isIdentity(1e-9));
  EXPECT_EQ(r.to_json()["components_for_95_percent"], 2);
}

TEST(LearningLle, KeepsTheNeighbourhoodOrderOfACurveAndReconstructsItLocally) {
  // An open spiral arc in 3-D: a 1-D manifold. Its first LLE coordinate must order points by t.
  dl::Rng rng(2);
  const Eigen::Index n = 300;
  Eigen::MatrixXf x(n, 3);
  Eigen::VectorXd t(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    t(i) = 3.0 * rng.uniform_double();
    x.row(i) << static_cast<float>(std::cos(t(i))), static_cast<float>(std::sin(t(i))),
        static_cast<float>(0.3 * t(i));
  }
  dl::LleOptions options;
  options.neighbours = 8;
  options.dimensions = 3;
  const auto r = dl::locally_linear_embedding(x, options);
  ASSERT_EQ(r.embedding.rows(), n);
  ASSERT_EQ(r.embedding.cols(), 3);
  // Neighbourhoods along the curve (by t) must be neighbourhoods in the embedding.
  const auto nearest = [&](const auto& distance, Eigen::Index i, int k) {
    std::vector<Eigen::Index> idx(static_cast<std::size_t>(n));
    std::iota(idx.begin(), idx.end(), Eigen::Index{0});
    idx.erase(idx.begin() + i);
    std::partial_sort(idx.begin(), idx.begin() + k, idx.end(),
                      [&](auto a, auto b) { return distance(i, a) < distance(i, b); });
    idx.resize(static_cast<std::size_t>(k));
    std::sort(idx.begin(), idx.end());
    return idx;
  };
  const auto along = [&](Eigen::Index i, Eigen::Index j) { return std::abs(t(i) - t(j)); };
  const auto embedded = [&](Eigen::Index i, Eigen::Index j) {
    return (r.embedding.row(i) - r.embedding.row(j)).squaredNorm();
  };
  double kept = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto a = nearest(along, i, 6), b = nearest(embedded, i, 6);
    std::vector<Eigen::Index> common;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
    kept += static_cast<double>(common.size()) / 6.0;
  }
  EXPECT_GT(kept / static_cast<double>(n), 0.9);
  // A random 3-D scatter keeps far fewer: the test can fail.
  Eigen::MatrixXd shuffled = r.embedding;
  for (Eigen::Index i = 0; i < n; ++i) shuffled.row(i) = r.embedding.row((i * 7919) % n);
  double kept_random = 0.0;
  const auto embedded_random = [&](Eigen::Index i, Eigen::Index j) {
    return (shuffled.row(i) - shuffled.row(j)).squaredNorm();
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto a = nearest(along, i, 6), b = nearest(embedded_random, i, 6);
    std::vector<Eigen::Index> common;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(common));
    kept_random += static_cast<double>(common.size()) / 6.0;
  }
  EXPECT_LT(kept_random / static_cast<double>(n), 0.3);
  EXPECT_LT(r.reconstruction_error, 1e-4);
  EXPECT_NEAR(r.embedding_cost, r.eigenvalues.sum(), 1e-12);
  // Neighbours are the k closest points, nearest first, never the point itself.
  for (std::size_t i = 0; i < r.neighbours.size(); ++i) {
    EXPECT_EQ(r.neighbours[i].size(), 8U);
    EXPECT_EQ(
        std::count(r.neighbours[i].begin(), r.neighbours[i].end(), static_cast<Eigen::Index>(i)),
        0);
  }
}

TEST(LearningLle, IsDeterministicAndRejectsImpossibleRequests) {
  Eigen::MatrixXf x = Eigen::MatrixXf::Random(50, 4);
  const auto a = dl::locally_linear_embedding(x);
  const auto b = dl::locally_linear_embedding(x);
  EXPECT_TRUE(a.embedding.isApprox(b.embedding, 1e-9));
  dl::LleOptions too_many;
  too_many.neighbours = 60;
  EXPECT_THROW((void)dl::locally_linear_embedding(x, too_many), std::invalid_argument);
}
