#include "datethin/runtime/config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

namespace datethin::runtime {
namespace {

const char* type_name(ConfigType t) {
  switch (t) {
    case ConfigType::number:
      return "a number";
    case ConfigType::integer:
      return "an integer";
    case ConfigType::boolean:
      return "true or false";
    case ConfigType::string:
      return "a string";
    case ConfigType::string_list:
      return "a list of strings";
  }
  return "?";
}

bool has_type(const nlohmann::json& v, ConfigType t) {
  switch (t) {
    case ConfigType::number:
      return v.is_number();
    case ConfigType::integer:
      return v.is_number_integer() ||
             (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
    case ConfigType::boolean:
      return v.is_boolean();
    case ConfigType::string:
      return v.is_string();
    case ConfigType::string_list:
      return v.is_array() &&
             std::all_of(v.begin(), v.end(), [](const auto& e) { return e.is_string(); });
  }
  return false;
}

// A value as messages show it: scalars as JSON (long strings cut), containers by size only (a dump
// of a deeply nested value would recurse once per level and could fill the stack).
std::string shown(const nlohmann::json& v) {
  if (v.is_array()) return "an array of " + std::to_string(v.size()) + " elements";
  if (v.is_object()) return "an object of " + std::to_string(v.size()) + " keys";
  std::string text = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text;
}

// Integers must fit long long, which Config::integer returns: 2^63 and beyond (or a float
// written like 1e300) would overflow the conversion.
bool fits_int64(const nlohmann::json& v) {
  if (v.is_number_unsigned())
    return v.get<std::uint64_t>() <=
           static_cast<std::uint64_t>(std::numeric_limits<long long>::max());
  if (v.is_number_integer()) return true;
  const double d = v.get<double>();
  return d >= -9223372036854775808.0 && d < 9223372036854775808.0;
}

// A bound as a person writes it: 65535, 0.1, 1e+06 (std::to_string gave 65535.000000).
std::string bound_text(const std::optional<double>& bound, const char* none) {
  if (!bound) return none;
  std::ostringstream s;
  s << std::setprecision(10) << *bound;
  return s.str();
}

std::string range_text(const ConfigKey& k) {
  return "[" + bound_text(k.min, "-inf") + ", " + bound_text(k.max, "inf") + "]";
}

}  // namespace

ConfigSchema& ConfigSchema::add(ConfigKey key) {
  for (const auto& k : keys_) {
    if (k.name == key.name) throw std::logic_error("config key declared twice: " + key.name);
  }
  keys_.push_back(std::move(key));
  return *this;
}

ConfigSchema& ConfigSchema::number(std::string name, double default_value, std::string help,
                                   std::optional<double> min, std::optional<double> max) {
  return add({std::move(name), ConfigType::number, default_value, std::move(help), min, max, {}});
}
ConfigSchema& ConfigSchema::integer(std::string name, long long default_value, std::string help,
                                    std::optional<double> min, std::optional<double> max) {
  return add({std::move(name), ConfigType::integer, default_value, std::move(help), min, max, {}});
}
ConfigSchema& ConfigSchema::boolean(std::string name, bool default_value, std::string help) {
  return add({std::move(name), ConfigType::boolean, default_value, std::move(help), {}, {}, {}});
}
ConfigSchema& ConfigSchema::string(std::string name, std::string default_value, std::string help,
                                   std::vector<std::string> choices) {
  return add({std::move(name),
              ConfigType::string,
              default_value,
              std::move(help),
              {},
              {},
              std::move(choices)});
}
ConfigSchema& ConfigSchema::string_list(std::string name, std::vector<std::string> default_value,
                                        std::string help) {
  return add(
      {std::move(name), ConfigType::string_list, default_value, std::move(help), {}, {}, {}});
}

Config ConfigSchema::validate(const nlohmann::json& document, const std::string& origin) const {
  if (!document.is_object()) {
    throw ConfigError("config " + origin + ": expected a JSON object at the top level");
  }
  nlohmann::json values = nlohmann::json::object();
  for (const auto& k : keys_) values[k.name] = k.default_value;

  for (const auto& item : document.items()) {
    // Named copies, not structured bindings: clang 14 (the fuzz build) cannot capture those.
    const std::string& name = item.key();
    const nlohmann::json& value = item.value();
    const auto it = std::find_if(keys_.begin(), keys_.end(),
                                 [&](const ConfigKey& k) { return k.name == name; });
    if (it == keys_.end()) {
      std::string known;
      for (const auto& k : keys_) known += (known.empty() ? "" : ", ") + k.name;
      throw ConfigError("config " + origin + ": unknown key '" + name +
                        "' (known keys: " + (known.empty() ? "none" : known) + ")");
    }
    const ConfigKey& k = *it;
    if (!has_type(value, k.type)) {
      throw ConfigError("config " + origin + ": key '" + name + "' must be " + type_name(k.type) +
                        ", got " + shown(value));
    }
    if (k.type == ConfigType::integer && !fits_int64(value)) {
      throw ConfigError("config " + origin + ": key '" + name + "' = " + shown(value) +
                        " does not fit a 64-bit integer");
    }
    if (k.type == ConfigType::number || k.type == ConfigType::integer) {
      const double v = value.get<double>();
      if (!std::isfinite(v) || (k.min && v < *k.min) || (k.max && v > *k.max)) {
        throw ConfigError("config " + origin + ": key '" + name + "' = " + shown(value) +
                          " is outside its range " + range_text(k));
      }
    }
    if (k.type == ConfigType::string && !k.choices.empty() &&
        std::find(k.choices.begin(), k.choices.end(), value.get<std::string>()) ==
            k.choices.end()) {
      std::string choices;
      for (const auto& c : k.choices) choices += (choices.empty() ? "" : ", ") + c;
      throw ConfigError("config " + origin + ": key '" + name + "' = " + shown(value) +
                        " is not one of: " + choices);
    }
    values[name] = value;
  }
  return Config(std::move(values));
}

namespace {
nlohmann::json parse_json(const std::string& text, const std::string& origin) {
  try {
    // Comments allowed: --print-config writes each key's help as a // comment, and what it prints
    // must load back.
    return nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/true,
                                 /*ignore_comments=*/true);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e400
    throw ConfigError("config " + origin + ": not valid JSON: " + e.what());
  }
}
}  // namespace

Config ConfigSchema::parse(const std::string& text, const std::string& origin) const {
  return validate(parse_json(text, origin), origin);
}

Config ConfigSchema::load(const std::string& path,
                          const std::vector<std::string>& overrides) const {
  nlohmann::json document = nlohmann::json::object();
  if (!path.empty()) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
      throw ConfigError("config " + path + ": is a directory");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ConfigError("config " + path + ": cannot open file");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw ConfigError("config " + path + ": read failed");
    document = parse_json(text.str(), path);
    // No overrides, or not an object to put them in (validate names that problem).
    if (overrides.empty() || !document.is_object()) return validate(document, path);
  }
  for (const auto& text : overrides) {
    const auto eq = text.find('=');
    const std::string name = text.substr(0, eq);
    const auto key = std::find_if(keys_.begin(), keys_.end(),
                                  [&](const ConfigKey& k) { return k.name == name; });
    if (eq == std::string::npos || name.empty())
      throw ConfigError("--set " + text + ": expected KEY=VALUE");
    if (key == keys_.end())
      throw ConfigError("--set " + text + ": unknown key '" + name +
                        "' (--print-config lists them)");
    const std::string value = text.substr(eq + 1);
    switch (key->type) {
      case ConfigType::string:
        document[name] = value;
        break;
      case ConfigType::string_list: {
        nlohmann::json list = nlohmann::json::array();
        for (std::size_t start = 0; !value.empty() && start <= value.size();) {
          const auto comma = std::min(value.find(',', start), value.size());
          list.push_back(value.substr(start, comma - start));
          start = comma + 1;
        }
        document[name] = list;
        break;
      }
      default:  // numbers and booleans as JSON literals; validate() checks the type and range
        try {
          document[name] = nlohmann::json::parse(value);
        } catch (const nlohmann::json::exception&) {
          throw ConfigError("--set " + text + ": '" + value + "' is not a value");
        }
    }
  }
  if (path.empty() && overrides.empty()) return defaults();
  return validate(document, path.empty() ? "--set" : path + " with --set");
}

Config ConfigSchema::defaults() const {
  return validate(nlohmann::json::object(), "(defaults)");
}

std::string ConfigSchema::describe() const {
  std::ostringstream s;
  s << "{\n";
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    const auto& k = keys_[i];
    s << "  \"" << k.name << "\": " << k.default_value.dump() << (i + 1 < keys_.size() ? "," : "")
      << "  // " << k.help;
    if (k.min || k.max) s << " " << range_text(k);
    s << "\n";
  }
  s << "}\n";
  return s.str();
}

const nlohmann::json& Config::at(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("config key not in schema: " + key);
  return *it;
}
double Config::number(const std::string& key) const {
  return at(key).get<double>();
}
void Config::read_numbers(std::initializer_list<NumberInto> table) const {
  for (const NumberInto& entry : table) entry.value = number(std::string(entry.key));
}
long long Config::integer(const std::string& key) const {
  const nlohmann::json& v = at(key);
  // Exact for integers written as such; whole floats (2.0) were checked to fit by validate().
  return v.is_number_integer() ? v.get<long long>() : static_cast<long long>(v.get<double>());
}
bool Config::boolean(const std::string& key) const {
  return at(key).get<bool>();
}
std::string Config::string(const std::string& key) const {
  return at(key).get<std::string>();
}
std::vector<std::string> Config::string_list(const std::string& key) const {
  return at(key).get<std::vector<std::string>>();
}

void check_label(const std::string& what, const std::string& value, bool required) {
  if (required && value.empty()) throw ConfigError(what + " must not be empty");
  if (value.size() > kMaxLabelChars) {
    throw ConfigError(what + " is " + std::to_string(value.size()) + " characters long; at most " +
                      std::to_string(kMaxLabelChars) + " fit the contract");
  }
}

}  // namespace datethin::runtime
