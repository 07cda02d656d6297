#pragma once
// The one place that converts topic samples to and from JSON (recorder export, topic tool,
// tests). Built on the field lists of fields.hpp.
//
// Mapping: numbers as JSON numbers, except non-finite floats as the strings "NaN", "Infinity",
// "-Infinity" (JSON has no such numbers, and bad-input tests must be able to send them); enums
// by name ("TASK_THINNING"); bounded strings as strings; arrays and sequences as JSON arrays,
// except octet sequences (image bytes) as base64 strings. from_json leaves absent fields at
// zero and rejects unknown fields, wrong types and over-long strings, naming the field path.

#include "datethin/dds/fields.hpp"
#include "datethin/dds/sample.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace datethin::dds {

class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string base64_encode(std::span<const std::uint8_t> bytes);
std::vector<std::uint8_t> base64_decode(std::string_view text);  // throws JsonError

namespace detail {

template <class T>
struct IsCharArray : std::false_type {};
template <std::size_t N>
struct IsCharArray<char[N]> : std::true_type {};

template <class F>
nlohmann::json value_to_json(const F& f);

struct ToJsonVisitor {
  nlohmann::json& out;
  template <class F>
  void operator()(const char* name, const F& f) {
    out[name] = value_to_json(f);
  }
};

template <class F>
nlohmann::json value_to_json(const F& f) {
  if constexpr (std::is_same_v<F, bool>) {
    return f;
  } else if constexpr (NamedEnum<F>) {
    return std::string(enum_name(f));
  } else if constexpr (std::is_floating_point_v<F>) {
    if (std::isnan(f)) return "NaN";
    if (std::isinf(f)) return f > 0 ? "Infinity" : "-Infinity";
    return f;
  } else if constexpr (std::is_arithmetic_v<F>) {
    return f;
  } else if constexpr (IsCharArray<F>::value) {
    return std::string(get_string(f));
  } else if constexpr (std::is_array_v<F>) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : f) a.push_back(value_to_json(e));
    return a;
  } else if constexpr (DdsSequence<F>) {
    using E = SequenceElement<F>;
    if constexpr (std::is_same_v<E, std::uint8_t>) {
      return base64_encode(view(f));
    } else {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& e : view(f)) a.push_back(value_to_json(e));
      return a;
    }
  } else {
    static_assert(HasFields<const F>, "no field list for this type in fields.hpp");
    nlohmann::json o = nlohmann::json::object();
    ToJsonVisitor v{o};
    visit_fields(v, f);
    return o;
  }
}

template <class F>
void value_from_json(const nlohmann::json& j, F& f, const std::string& path);

// Whether a struct has a field named `key`.
struct KeyProbe {
  const std::string& key;
  bool known = false;
  template <class G>
  void operator()(const char* name, G&) {
    known = known || key == name;
  }
};

struct FromJsonVisitor {
  const nlohmann::json& in;
  const std::string& path;
  std::size_t used = 0;
  template <class F>
  void operator()(const char* name, F& f) {
    const auto it = in.find(name);
    if (it == in.end()) return;
    ++used;
    value_from_json(*it, f, path.empty() ? std::string(name) : path + "." + name);
  }
};

// The IDL bound N of each `sequence<T, N> name` field (idl/datethin.idl), by field name (each is
// unique): from_json refuses a longer sequence, which Cyclone's CDR code would refuse later with
// no field named (a recorder or datethin-topic writing it got "malformed bytes").
inline constexpr std::pair<std::string_view, std::size_t> kSequenceBounds[] = {
    {"pixels", datethin_MAX_IMAGE_BYTES},  {"fruitlets", datethin_MAX_FRUITLETS_PER_SPIKELET},
    {"spikelets", datethin_MAX_SPIKELETS}, {"weights", datethin_MAX_DMP_WEIGHTS},
    {"waypoints", datethin_MAX_WAYPOINTS}, {"counters", datethin_MAX_STATUS_COUNTERS},
};

// The bound of the sequence at `path` ("spikelets[3].fruitlets" -> fruitlets); 0 when unknown.
inline std::size_t sequence_bound(const std::string& path) {
  const auto dot = path.rfind('.');
  const std::string_view field =
      dot == std::string::npos ? std::string_view(path) : std::string_view(path).substr(dot + 1);
  for (const auto& [name, bound] : kSequenceBounds) {
    if (name == field) return bound;
  }
  return 0;
}

// A JSON value for a message: scalars as JSON, cut at 40 characters; containers by size only (a
// dump of a deeply nested value recurses once per level).
inline std::string shown(const nlohmann::json& j) {
  if (j.is_array()) return "an array of " + std::to_string(j.size()) + " elements";
  if (j.is_object()) return "an object of " + std::to_string(j.size()) + " keys";
  std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return text.size() > 40 ? text.substr(0, 37) + "..." : text;
}

[[noreturn]] inline void fail(const std::string& path, const std::string& what) {
  throw JsonError("field '" + (path.empty() ? std::string("(root)") : path) + "': " + what);
}

// By name: an unknown name lists the known ones.
template <class F>
void enum_from_json(const nlohmann::json& j, F& f, const std::string& path) {
  if (!j.is_string()) fail(path, "expected an enum name, got " + shown(j));
  const auto& names = EnumNames<F>::names;
  const std::string s = j.get<std::string>();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (s == names[i]) {
      f = static_cast<F>(i);
      return;
    }
  }
  std::string all;
  for (const auto* n : names) all += (all.empty() ? "" : ", ") + std::string(n);
  fail(path, "unknown value '" + s + "' (one of: " + all + ")");
}

// A number, or "NaN", "Infinity", "-Infinity" (to_json writes non-finite values so).
template <class F>
void float_from_json(const nlohmann::json& j, F& f, const std::string& path) {
  if (j.is_number()) {
    f = j.get<F>();
  } else if (j.is_string() && (j == "NaN" || j == "Infinity" || j == "-Infinity")) {
    const std::string s = j.get<std::string>();
    f = s == "NaN" ? std::numeric_limits<F>::quiet_NaN()
                   : (s == "Infinity" ? std::numeric_limits<F>::infinity()
                                      : -std::numeric_limits<F>::infinity());
  } else {
    fail(path, "expected a number, got " + shown(j));
  }
}

// An integer that fits F.
template <class F>
void integer_from_json(const nlohmann::json& j, F& f, const std::string& path) {
  if (!j.is_number_integer()) fail(path, "expected an integer, got " + shown(j));
  if constexpr (std::is_unsigned_v<F>) {
    if (!j.is_number_unsigned() && j.get<std::int64_t>() < 0) {
      fail(path, "expected a non-negative integer, got " + j.dump());
    }
    const auto v = j.get<std::uint64_t>();
    if (v > std::numeric_limits<F>::max()) fail(path, "integer " + j.dump() + " does not fit");
    f = static_cast<F>(v);
  } else {
    const auto v = j.get<std::int64_t>();
    if (v < std::numeric_limits<F>::min() || v > std::numeric_limits<F>::max()) {
      fail(path, "integer " + j.dump() + " does not fit");
    }
    f = static_cast<F>(v);
  }
}

// A bounded IDL string (char[N]).
template <class F>
void string_from_json(const nlohmann::json& j, F& f, const std::string& path) {
  if (!j.is_string()) fail(path, "expected a string, got " + shown(j));
  const std::string& text = j.get_ref<const std::string&>();
  // A NUL would end the C string early: "a\u0000b" would silently become "a".
  if (text.find('\0') != std::string::npos) fail(path, "string contains a NUL character");
  if (!set_string(f, text)) {
    fail(path, "string longer than its bound of " + std::to_string(sizeof(F) - 1) + " characters");
  }
}

// An IDL sequence: octets as base64, anything else as an array; both within the IDL bound.
template <class F>
void sequence_from_json(const nlohmann::json& j, F& f, const std::string& path) {
  using E = SequenceElement<F>;
  if constexpr (std::is_same_v<E, std::uint8_t>) {
    if (!j.is_string()) fail(path, std::string("expected a base64 string, got ") + j.type_name());
    std::vector<std::uint8_t> bytes;
    try {
      bytes = base64_decode(j.get<std::string>());
    } catch (const JsonError& e) {
      fail(path, e.what());
    }
    if (const std::size_t bound = sequence_bound(path); bound != 0 && bytes.size() > bound) {
      fail(path, std::to_string(bytes.size()) + " bytes, more than its bound of " +
                     std::to_string(bound));
    }
    auto out = allocate(f, bytes.size());
    std::copy(bytes.begin(), bytes.end(), out.begin());
  } else {
    if (!j.is_array()) fail(path, "expected an array, got " + shown(j));
    if (const std::size_t bound = sequence_bound(path); bound != 0 && j.size() > bound) {
      fail(path,
           std::to_string(j.size()) + " elements, more than its bound of " + std::to_string(bound));
    }
    auto out = allocate(f, j.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      value_from_json(j[i], out[i], path + "[" + std::to_string(i) + "]");
    }
  }
}

// A struct by its field list (fields.hpp); an unknown key is named.
template <class F>
void struct_from_json(const nlohmann::json& j, F& f, const std::string& path) {
  static_assert(HasFields<F>, "no field list for this type in fields.hpp");
  if (!j.is_object()) fail(path, "expected an object, got " + shown(j));
  FromJsonVisitor v{j, path};
  visit_fields(v, f);
  if (v.used != j.size()) {
    // Name the first unknown key.
    for (const auto& [key, value] : j.items()) {
      KeyProbe probe{key};
      visit_fields(probe, f);
      if (!probe.known) fail(path.empty() ? key : path + "." + key, "unknown field");
    }
  }
}

template <class F>
void value_from_json(const nlohmann::json& j, F& f, const std::string& path) {
  if constexpr (std::is_same_v<F, bool>) {
    if (!j.is_boolean()) fail(path, "expected true or false, got " + shown(j));
    f = j.get<bool>();
  } else if constexpr (NamedEnum<F>) {
    enum_from_json(j, f, path);
  } else if constexpr (std::is_floating_point_v<F>) {
    float_from_json(j, f, path);
  } else if constexpr (std::is_integral_v<F>) {
    integer_from_json(j, f, path);
  } else if constexpr (IsCharArray<F>::value) {
    string_from_json(j, f, path);
  } else if constexpr (std::is_array_v<F>) {
    constexpr std::size_t n = std::extent_v<F>;
    if (!j.is_array() || j.size() != n)
      fail(path, "expected an array of " + std::to_string(n) + " elements");
    for (std::size_t i = 0; i < n; ++i)
      value_from_json(j[i], f[i], path + "[" + std::to_string(i) + "]");
  } else if constexpr (DdsSequence<F>) {
    sequence_from_json(j, f, path);
  } else {
    struct_from_json(j, f, path);
  }
}

// Finds the first NaN or infinite number in a sample. Named = false builds no strings and only says
// whether there is one: every sample a service takes is checked (ArmState arrives 2000 times a
// second at 20x) and almost all are finite; Named = true, run once one was found, names its path.
template <bool Named>
struct NonFiniteFinder {
  struct NoPath {};
  using Path = std::conditional_t<Named, std::string, NoPath>;
  Path path{};
  bool found = false;
  Path found_at{};

  static Path field(const Path& parent, const char* name) {
    if constexpr (Named)
      return parent.empty() ? std::string(name) : parent + "." + name;
    else
      return {};
  }
  static Path element(const Path& parent, std::size_t i) {
    if constexpr (Named)
      return parent + "[" + std::to_string(i) + "]";
    else
      return {};
  }
  template <class F>
  void operator()(const char* name, const F& f) {
    if (!found) visit_value(field(path, name), f);
  }
  template <class F>
  void visit_value(const Path& here, const F& f) {
    if (found) return;
    if constexpr (std::is_floating_point_v<F>) {
      if (!std::isfinite(f)) {
        found = true;
        found_at = here;
      }
    } else if constexpr (std::is_array_v<F> && !IsCharArray<F>::value) {
      for (std::size_t i = 0; i < std::extent_v<F> && !found; ++i)
        visit_value(element(here, i), f[i]);
    } else if constexpr (DdsSequence<F>) {
      if constexpr (!std::is_arithmetic_v<SequenceElement<F>> ||
                    std::is_floating_point_v<SequenceElement<F>>) {
        const auto v = view(f);
        for (std::size_t i = 0; i < v.size() && !found; ++i) visit_value(element(here, i), v[i]);
      }
    } else if constexpr (HasFields<const F>) {
      NonFiniteFinder inner{here};
      visit_fields(inner, f);
      found = inner.found;
      found_at = std::move(inner.found_at);
    }
  }
};

}  // namespace detail

template <class T>
nlohmann::json to_json(const T& sample) {
  return detail::value_to_json(sample);
}

// Fills `sample` (zero-initialised, or an Owned<T>) from `j`. Throws JsonError naming the field.
template <class T>
void from_json(const nlohmann::json& j, T& sample) {
  detail::value_from_json(j, sample, "");
}

// The path of the first NaN or infinite number in `sample` ("header.x", "waypoints[3].t_s").
template <class T>
std::optional<std::string> find_non_finite(const T& sample) {
  detail::NonFiniteFinder<false> quick;
  visit_fields(quick, sample);
  if (!quick.found) return std::nullopt;
  detail::NonFiniteFinder<true> named;
  visit_fields(named, sample);
  return named.found_at;
}

}  // namespace datethin::dds
