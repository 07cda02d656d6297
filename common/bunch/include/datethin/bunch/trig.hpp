#pragma once
// Sine and cosine of an angle given in turns (1 turn = 2 pi), in plain arithmetic.
//
// Why not std::sin/std::cos: the fruitlet spiral takes one of each per fruitlet (about 5,000 per
// bunch), and glibc's sincos costs about 140 instructions; this costs about 40. It also does not
// depend on the C library's implementation, which helps the "same bunch on another machine" promise
// (DESIGN 4.1). Range reduction is exact in turns: subtracting a nearby integer or quarter from a
// double of moderate size loses no bits, so there is no pi-multiple rounding to worry about.
#include <cmath>
#include <numbers>
#include <utility>

namespace datethin::bunch {

/// {sin, cos} of `turns` * 2 pi; absolute error below 1e-15 for |turns| < 1e6.
[[nodiscard]] inline std::pair<double, double> sin_cos_turns(double turns) {
  const double quarter_count = std::nearbyint(4.0 * turns);  // nearest multiple of 90 degrees
  const double rest_turns = turns - 0.25 * quarter_count;    // [-1/8, 1/8], exact
  const long quadrant = static_cast<long>(quarter_count) & 3L;
  const double x = rest_turns * (2.0 * std::numbers::pi);  // [-pi/4, pi/4]
  const double x2 = x * x;
  // Taylor series to x^15 / x^16: the first dropped terms are below 5e-17 on [-pi/4, pi/4].
  double s = 1.0 / 1307674368000.0;  // 1/15!
  s = s * -x2 + 1.0 / 6227020800.0;
  s = s * -x2 + 1.0 / 39916800.0;
  s = s * -x2 + 1.0 / 362880.0;
  s = s * -x2 + 1.0 / 5040.0;
  s = s * -x2 + 1.0 / 120.0;
  s = s * -x2 + 1.0 / 6.0;
  s = x - x * x2 * s;
  double c = 1.0 / 20922789888000.0;  // 1/16!
  c = c * -x2 + 1.0 / 87178291200.0;
  c = c * -x2 + 1.0 / 479001600.0;
  c = c * -x2 + 1.0 / 3628800.0;
  c = c * -x2 + 1.0 / 40320.0;
  c = c * -x2 + 1.0 / 720.0;
  c = c * -x2 + 1.0 / 24.0;
  c = c * -x2 + 0.5;
  c = 1.0 - x2 * c;
  switch (quadrant) {
    case 0:
      return {s, c};
    case 1:
      return {c, -s};
    case 2:
      return {-s, -c};
    default:
      return {-c, s};
  }
}

}  // namespace datethin::bunch
