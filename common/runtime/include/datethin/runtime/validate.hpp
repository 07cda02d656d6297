#pragma once
// Input validation: every service checks what it receives before acting on it, and turns a
// problem into a Rejection with a reason a person can act on. Nothing here throws on bad data.

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace datethin::runtime {

struct Rejection {
  std::string reason;
};

// Collects the first problem found; checks after a failure are skipped.
class Validator {
 public:
  Validator& finite(std::string_view field, double value);
  Validator& in_range(std::string_view field, double value, double min, double max);
  Validator& positive(std::string_view field, double value);
  Validator& size_equals(std::string_view field, std::size_t actual, std::size_t expected);
  Validator& size_at_most(std::string_view field, std::size_t actual, std::size_t max);
  Validator& non_empty(std::string_view field, std::string_view value);
  Validator& check(bool ok, std::string_view reason);

  [[nodiscard]] bool ok() const { return !rejection_; }
  [[nodiscard]] const std::optional<Rejection>& rejection() const { return rejection_; }

 private:
  void fail(std::string reason);
  std::optional<Rejection> rejection_;
};

}  // namespace datethin::runtime
