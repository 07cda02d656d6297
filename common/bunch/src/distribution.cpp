#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "datethin/bunch/distribution.hpp"
#include "datethin/bunch/random.hpp"
#include "datethin/bunch/trig.hpp"

namespace datethin::bunch {

double uniform(Engine& engine, double low, double high) {
  return low + (high - low) * uniform01(engine);
}

double triangular(Engine& engine, double minimum, double mode, double maximum) {
  const double u = uniform01(engine);
  const double range = maximum - minimum;
  if (range <= 0.0) return minimum;
  const double split = (mode - minimum) / range;
  if (u < split) return minimum + std::sqrt(u * range * (mode - minimum));
  return maximum - std::sqrt((1.0 - u) * range * (maximum - mode));
}

double normal(Engine& engine, double sigma) {
  const double u1 = 1.0 - uniform01(engine);  // (0, 1]
  const double u2 = uniform01(engine);
  return sigma * std::sqrt(-2.0 * std::log(u1)) * sin_cos_turns(u2).second;  // cos(2 pi u2)
}

double clipped_normal(Engine& engine, double sigma) {
  const double z = normal(engine, sigma);
  return std::clamp(z, -2.0 * sigma, 2.0 * sigma);
}

double Distribution::sample(Engine& engine) const {
  switch (kind) {
    case DistributionKind::uniform:
      return bunch::uniform(engine, a, b);
    case DistributionKind::triangular:
      return bunch::triangular(engine, a, b, c);
    case DistributionKind::bernoulli:
      return bunch::bernoulli(engine, a) ? 1.0 : 0.0;
    case DistributionKind::exponential:
      return bunch::exponential(engine, a);
    case DistributionKind::constant:
      return a;
  }
  return a;
}

double Distribution::mean() const {
  switch (kind) {
    case DistributionKind::uniform:
      return 0.5 * (a + b);
    case DistributionKind::triangular:
      return (a + b + c) / 3.0;
    case DistributionKind::bernoulli:
      return a;
    case DistributionKind::exponential:
      return 1.0 / a;
    case DistributionKind::constant:
      return a;
  }
  return a;
}

double Distribution::variance() const {
  switch (kind) {
    case DistributionKind::uniform:
      return (b - a) * (b - a) / 12.0;
    case DistributionKind::triangular:
      return (a * a + b * b + c * c - a * b - a * c - b * c) / 18.0;
    case DistributionKind::bernoulli:
      return a * (1.0 - a);
    case DistributionKind::exponential:
      return 1.0 / (a * a);
    case DistributionKind::constant:
      return 0.0;
  }
  return 0.0;
}

double Distribution::minimum() const {
  switch (kind) {
    case DistributionKind::exponential:
    case DistributionKind::bernoulli:
      return 0.0;
    default:
      return a;
  }
}

double Distribution::maximum() const {
  switch (kind) {
    case DistributionKind::uniform:
      return b;
    case DistributionKind::triangular:
      return c;
    case DistributionKind::bernoulli:
      return 1.0;
    case DistributionKind::exponential:
      return HUGE_VAL;
    case DistributionKind::constant:
      return a;
  }
  return a;
}

std::string Distribution::to_string() const {
  std::ostringstream out;
  switch (kind) {
    case DistributionKind::uniform:
      out << "U(" << a << ", " << b << ")";
      break;
    case DistributionKind::triangular:
      out << "Triang(" << a << ", " << b << ", " << c << ")";
      break;
    case DistributionKind::bernoulli:
      out << "Bern(" << a << ")";
      break;
    case DistributionKind::exponential:
      out << "Exp(rate " << a << ")";
      break;
    case DistributionKind::constant:
      out << "Const(" << a << ")";
      break;
  }
  return out.str();
}

}  // namespace datethin::bunch
