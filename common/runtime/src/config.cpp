#include "datethin/runtime/config.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace datethin::runtime {
namespace {

const char* type_name(ConfigType t) {
  switch (t) {
    case ConfigType::Number: return "a number";
    case ConfigType::Integer: return "an integer";
    case ConfigType::Boolean: return "true or false";
    case ConfigType::String: return "a string";
    case ConfigType::StringList: return "a list of strings";
  }
  return "?";
}

bool has_type(const nlohmann::json& v, ConfigType t) {
  switch (t) {
    case ConfigType::Number: return v.is_number();
    case ConfigType::Integer:
      return v.is_number_integer() ||
             (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
    case ConfigType::Boolean: return v.is_boolean();
    case ConfigType::String: return v.is_string();
    case ConfigType::StringList:
      return v.is_array() && std::all_of(v.begin(), v.end(), [](const auto& e) { return e.is_string(); });
  }
  return false;
}

std::string range_text(const ConfigKey& k) {
  std::ostringstream s;
  s << "[" << (k.min ? std::to_string(*k.min) : "-inf") << ", "
    << (k.max ? std::to_string(*k.max) : "inf") << "]";
  return s.str();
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
  return add({std::move(name), ConfigType::Number, default_value, std::move(help), min, max, {}});
}
ConfigSchema& ConfigSchema::integer(std::string name, long long default_value, std::string help,
                                    std::optional<double> min, std::optional<double> max) {
  return add({std::move(name), ConfigType::Integer, default_value, std::move(help), min, max, {}});
}
ConfigSchema& ConfigSchema::boolean(std::string name, bool default_value, std::string help) {
  return add({std::move(name), ConfigType::Boolean, default_value, std::move(help), {}, {}, {}});
}
ConfigSchema& ConfigSchema::string(std::string name, std::string default_value, std::string help,
                                   std::vector<std::string> choices) {
  return add({std::move(name), ConfigType::String, default_value, std::move(help), {}, {},
              std::move(choices)});
}
ConfigSchema& ConfigSchema::string_list(std::string name, std::vector<std::string> default_value,
                                        std::string help) {
  return add({std::move(name), ConfigType::StringList, default_value, std::move(help), {}, {}, {}});
}

Config ConfigSchema::validate(const nlohmann::json& document, const std::string& origin) const {
  if (!document.is_object()) {
    throw ConfigError("config " + origin + ": expected a JSON object at the top level");
  }
  nlohmann::json values = nlohmann::json::object();
  for (const auto& k : keys_) values[k.name] = k.default_value;

  for (const auto& [name, value] : document.items()) {
    const auto it = std::find_if(keys_.begin(), keys_.end(), [&](const ConfigKey& k) { return k.name == name; });
    if (it == keys_.end()) {
      std::string known;
      for (const auto& k : keys_) known += (known.empty() ? "" : ", ") + k.name;
      throw ConfigError("config " + origin + ": unknown key '" + name + "' (known keys: " +
                        (known.empty() ? "none" : known) + ")");
    }
    const ConfigKey& k = *it;
    if (!has_type(value, k.type)) {
      throw ConfigError("config " + origin + ": key '" + name + "' must be " + type_name(k.type) +
                        ", got " + value.dump());
    }
    if (k.type == ConfigType::Number || k.type == ConfigType::Integer) {
      const double v = value.get<double>();
      if (!std::isfinite(v) || (k.min && v < *k.min) || (k.max && v > *k.max)) {
        throw ConfigError("config " + origin + ": key '" + name + "' = " + value.dump() +
                          " is outside its range " + range_text(k));
      }
    }
    if (k.type == ConfigType::String && !k.choices.empty() &&
        std::find(k.choices.begin(), k.choices.end(), value.get<std::string>()) == k.choices.end()) {
      std::string choices;
      for (const auto& c : k.choices) choices += (choices.empty() ? "" : ", ") + c;
      throw ConfigError("config " + origin + ": key '" + name + "' = " + value.dump() +
                        " is not one of: " + choices);
    }
    values[name] = value;
  }
  return Config(std::move(values));
}

Config ConfigSchema::load(const std::string& path, const std::vector<std::string>& overrides) const {
  nlohmann::json document = nlohmann::json::object();
  if (!path.empty()) {
    std::ifstream in(path);
    if (!in) throw ConfigError("config " + path + ": cannot open file");
    try {
      document = nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
      throw ConfigError("config " + path + ": not valid JSON: " + e.what());
    }
    if (!document.is_object()) throw ConfigError("config " + path + ": expected a JSON object");
  }
  for (const auto& text : overrides) {
    const auto eq = text.find('=');
    const std::string name = text.substr(0, eq);
    const auto key = std::find_if(keys_.begin(), keys_.end(), [&](const ConfigKey& k) { return k.name == name; });
    if (eq == std::string::npos || name.empty()) throw ConfigError("--set " + text + ": expected KEY=VALUE");
    if (key == keys_.end()) throw ConfigError("--set " + text + ": unknown key '" + name + "' (--print-config lists them)");
    const std::string value = text.substr(eq + 1);
    switch (key->type) {
      case ConfigType::String: document[name] = value; break;
      case ConfigType::StringList: {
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
        document[name] = nlohmann::json::parse(value, nullptr, false);
        if (document[name].is_discarded()) throw ConfigError("--set " + text + ": '" + value + "' is not a value");
    }
  }
  if (path.empty() && overrides.empty()) return defaults();
  return validate(document, path.empty() ? "--set" : (overrides.empty() ? path : path + " with --set"));
}

Config ConfigSchema::defaults() const { return validate(nlohmann::json::object(), "(defaults)"); }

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
double Config::number(const std::string& key) const { return at(key).get<double>(); }
long long Config::integer(const std::string& key) const {
  return static_cast<long long>(at(key).get<double>());
}
bool Config::boolean(const std::string& key) const { return at(key).get<bool>(); }
std::string Config::string(const std::string& key) const { return at(key).get<std::string>(); }
std::vector<std::string> Config::string_list(const std::string& key) const {
  return at(key).get<std::vector<std::string>>();
}

}  // namespace datethin::runtime
