// Training on several threads (grid search): its own binary, labelled `tsan` as well as `unit`,
// so scripts/test-tsan.sh runs it under ThreadSanitizer without the rest of the learning tests.
#include <gtest/gtest.h>

#include "datethin/learning/grid_search.hpp"
#include "test_support.hpp"

namespace dl = datethin::learning;
using dl::test::fast_options;
using dl::test::smooth_dataset;

TEST(LearningGridSearch, ResultDoesNotDependOnThreadCountAndReportsEveryConfiguration) {
  const dl::Dataset train = smooth_dataset(160, 51);
  auto options = fast_options();
  options.max_epochs = 40;
  const auto grid = dl::grid_preset("quick");
  std::vector<std::size_t> seen;
  const auto one = dl::grid_search(train, grid, options, 17, 1, [&](const dl::GridProgress& p) {
    seen.push_back(p.index);
    EXPECT_EQ(p.total, grid.points().size());
    EXPECT_EQ(p.completed, seen.size());
  });
  const auto two = dl::grid_search(train, grid, options, 17, 2);
  EXPECT_EQ(seen.size(), grid.points().size());
  EXPECT_EQ(one.best_index, two.best_index);
  ASSERT_EQ(one.results.size(), two.results.size());
  for (std::size_t i = 0; i < one.results.size(); ++i) {
    EXPECT_EQ(one.results[i].history.validation_mae, two.results[i].history.validation_mae);
    EXPECT_EQ(one.results[i].hyperparameters, grid.points()[i]);
  }
  EXPECT_EQ(one.best.model.network.parameters(), two.best.model.network.parameters());
  for (const auto& r : one.results)
    EXPECT_GE(r.history.best_validation_mae,
              one.results[one.best_index].history.best_validation_mae);
}
