#include "datethin/runtime/validate.hpp"

#include <sstream>

namespace datethin::runtime {
namespace {
std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

void Validator::fail(std::string reason) {
  if (!refusal_) refusal_ = Refusal(stage_, RefusalCode::invalid_input, std::move(reason));
}

Validator& Validator::finite(std::string_view field, double value) {
  if (ok() && !std::isfinite(value))
    fail(std::string(field) + " is not finite (" + number(value) + ")");
  return *this;
}

Validator& Validator::in_range(std::string_view field, double value, double min, double max) {
  finite(field, value);
  if (ok() && (value < min || value > max)) {
    fail(std::string(field) + " = " + number(value) + " is outside [" + number(min) + ", " +
         number(max) + "]");
  }
  return *this;
}

Validator& Validator::positive(std::string_view field, double value) {
  finite(field, value);
  if (ok() && !(value > 0.0))
    fail(std::string(field) + " = " + number(value) + " must be positive");
  return *this;
}

Validator& Validator::size_equals(std::string_view field, std::size_t actual,
                                  std::size_t expected) {
  if (ok() && actual != expected) {
    fail(std::string(field) + " has " + std::to_string(actual) + " elements, expected " +
         std::to_string(expected));
  }
  return *this;
}

Validator& Validator::size_at_most(std::string_view field, std::size_t actual, std::size_t max) {
  if (ok() && actual > max) {
    fail(std::string(field) + " has " + std::to_string(actual) + " elements, at most " +
         std::to_string(max) + " allowed");
  }
  return *this;
}

Validator& Validator::non_empty(std::string_view field, std::string_view value) {
  if (ok() && value.empty()) fail(std::string(field) + " is empty");
  return *this;
}

Validator& Validator::check(bool condition, std::string_view reason) {
  if (ok() && !condition) fail(std::string(reason));
  return *this;
}

Validator& Validator::unit_quaternion(std::string_view field, double w, double x, double y,
                                      double z) {
  const double norm = std::sqrt(w * w + x * x + y * y + z * z);
  if (ok() && !(std::abs(norm - 1.0) <= limits::kUnitQuaternionTolerance)) {
    fail(std::string(field) + " is not a unit quaternion (norm " + number(norm) + ")");
  }
  return *this;
}

Validator& Validator::distance_at_most(std::string_view field, double x, double y, double z,
                                       double max) {
  return in_range(std::string(field) + " distance from the base", std::sqrt(x * x + y * y + z * z),
                  0.0, max);
}

Validator& Validator::known(std::string_view field, std::uint32_t raw, std::size_t count,
                            std::string_view type) {
  if (ok() && raw >= count)
    fail(std::string(field) + " " + std::to_string(raw) + " is not " + std::string(type));
  return *this;
}

}  // namespace datethin::runtime
