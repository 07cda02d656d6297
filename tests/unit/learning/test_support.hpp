#pragma once
#include <cmath>
#include <filesystem>
#include <string>

#include "datethin/learning/dataset.hpp"
#include "datethin/learning/mlp.hpp"
#include "datethin/learning/random.hpp"

namespace datethin::learning::test {

/// Two inputs in [0, 1], one smooth output in a positive range (so MSAE is defined).
inline Dataset smooth_dataset(Eigen::Index n, std::uint64_t seed, float noise = 0.0F) {
  Rng rng(seed);
  Dataset d{{"a", "b"}, {"y"}, Eigen::MatrixXf(n, 2), Eigen::MatrixXf(n, 1)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const float a = rng.uniform_float();
    const float b = rng.uniform_float();
    d.inputs(i, 0) = a;
    d.inputs(i, 1) = b;
    d.outputs(i, 0) = 2.0F + std::sin(3.0F * a) + b * b + noise * static_cast<float>(rng.normal());
  }
  return d;
}

/// Training short enough for unit tests.
inline TrainingOptions fast_options() {
  TrainingOptions o;
  o.max_epochs = 200;
  o.patience = 40;
  return o;
}

inline std::filesystem::path temp_dir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(DATETHIN_TEST_TMP) / "learning_tmp" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace datethin::learning::test
