#pragma once
// The five kinds of distribution of thesis Table 2 as plain data.
#include <string>

#include "datethin/bunch/random.hpp"

namespace datethin::bunch {

enum class DistributionKind { uniform, triangular, bernoulli, exponential, constant };

/// One cell of Table 2. Parameter meaning per kind:
///   uniform(a, b); triangular(a = min, b = mode, c = max); bernoulli(a = p);
///   exponential(a = rate, mean 1 / a); constant(a).
struct Distribution {
  DistributionKind kind{DistributionKind::constant};
  double a{0.0};
  double b{0.0};
  double c{0.0};

  [[nodiscard]] static constexpr Distribution uniform(double low, double high) {
    return {DistributionKind::uniform, low, high, 0.0};
  }
  [[nodiscard]] static constexpr Distribution triangular(double minimum, double mode,
                                                         double maximum) {
    return {DistributionKind::triangular, minimum, mode, maximum};
  }
  [[nodiscard]] static constexpr Distribution bernoulli(double p) {
    return {DistributionKind::bernoulli, p, 0.0, 0.0};
  }
  [[nodiscard]] static constexpr Distribution exponential(double rate) {
    return {DistributionKind::exponential, rate, 0.0, 0.0};
  }
  [[nodiscard]] static constexpr Distribution constant(double value) {
    return {DistributionKind::constant, value, 0.0, 0.0};
  }

  /// One draw. Bernoulli gives 0 or 1; constant consumes no engine output.
  [[nodiscard]] double sample(Engine& engine) const;
  [[nodiscard]] double mean() const;
  [[nodiscard]] double variance() const;
  [[nodiscard]] double minimum() const;
  [[nodiscard]] double maximum() const;
  /// E.g. "Triang(20, 25, 30)".
  [[nodiscard]] std::string to_string() const;
};

}  // namespace datethin::bunch
