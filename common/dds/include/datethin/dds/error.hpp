#pragma once
// Every Cyclone DDS return code is checked; a failure becomes an Error carrying the code and
// dds_strretcode's text, with what was being attempted.

#include <dds/dds.h>

#include <stdexcept>
#include <string>

namespace datethin::dds {

class Error : public std::runtime_error {
 public:
  Error(const std::string& what, dds_return_t code)
      : std::runtime_error(what + ": " + dds_strretcode(code) + " (" + std::to_string(code) + ")"),
        code_(code) {}
  [[nodiscard]] dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};

// For calls that return an entity handle or a count: negative means failure.
inline dds_entity_t check_entity(dds_entity_t result, const char* what) {
  if (result < 0) throw Error(what, result);
  return result;
}

inline dds_return_t check(dds_return_t result, const char* what) {
  if (result < 0) throw Error(what, result);
  return result;
}

}  // namespace datethin::dds
