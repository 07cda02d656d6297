#pragma once
// JSON configuration validated against a schema that each service declares.
//
// A config file is a flat JSON object. Every key must be known to the schema, have the declared
// type and lie in its range; anything else is an error that names the file, the key and the
// problem. Keys that are absent take their defaults, so an empty object is a valid config.

#include <nlohmann/json.hpp>

#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace datethin::runtime {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Most characters of a label the samples carry (string<32> in the IDL: camera_id, sonar_id,
// arm_id, the tree and row labels).
inline constexpr std::size_t kMaxLabelChars = 31;

// Throws ConfigError when `value` is longer than kMaxLabelChars, or empty and `required`. `what`
// names the setting: "config key 'camera_id'" or "--arm-id".
void check_label(const std::string& what, const std::string& value, bool required);

enum class ConfigType { number, integer, boolean, string, string_list };

struct ConfigKey {
  std::string name;
  ConfigType type;
  nlohmann::json default_value;
  std::string help;
  std::optional<double> min;  // numbers and integers only
  std::optional<double> max;
  std::vector<std::string> choices;  // strings only; empty means any
};

class Config;

class ConfigSchema {
 public:
  ConfigSchema& number(std::string name, double default_value, std::string help,
                       std::optional<double> min = std::nullopt,
                       std::optional<double> max = std::nullopt);
  ConfigSchema& integer(std::string name, long long default_value, std::string help,
                        std::optional<double> min = std::nullopt,
                        std::optional<double> max = std::nullopt);
  ConfigSchema& boolean(std::string name, bool default_value, std::string help);
  ConfigSchema& string(std::string name, std::string default_value, std::string help,
                       std::vector<std::string> choices = {});
  ConfigSchema& string_list(std::string name, std::vector<std::string> default_value,
                            std::string help);

  // Validates `document` (from `origin`, used in messages) and fills in defaults.
  [[nodiscard]] Config validate(const nlohmann::json& document, const std::string& origin) const;
  // Parses the text of a config file (from `origin`, used in messages) and validates it.
  [[nodiscard]] Config parse(const std::string& text, const std::string& origin) const;
  // Reads and validates a file (an empty path: the defaults), then applies `overrides`
  // ("KEY=VALUE", from --set; a string list as comma-separated items), validated the same way.
  [[nodiscard]] Config load(const std::string& path,
                            const std::vector<std::string>& overrides = {}) const;
  [[nodiscard]] Config defaults() const;

  [[nodiscard]] const std::vector<ConfigKey>& keys() const { return keys_; }
  // The defaults as JSON with each key's help as a // comment, for --print-config; parse() and
  // load() read it back (they allow comments).
  [[nodiscard]] std::string describe() const;

 private:
  ConfigSchema& add(ConfigKey key);
  std::vector<ConfigKey> keys_;
};

class Config {
 public:
  Config() = default;
  explicit Config(nlohmann::json values) : values_(std::move(values)) {}

  [[nodiscard]] double number(const std::string& key) const;
  [[nodiscard]] long long integer(const std::string& key) const;
  [[nodiscard]] bool boolean(const std::string& key) const;
  [[nodiscard]] std::string string(const std::string& key) const;
  [[nodiscard]] std::vector<std::string> string_list(const std::string& key) const;
  [[nodiscard]] const nlohmann::json& json() const { return values_; }

  // A settings struct read as a table, key beside the member it fills: one statement, no key
  // written twice (an unknown key throws as number() does).
  struct NumberInto {
    std::string_view key;
    double& value;
  };
  void read_numbers(std::initializer_list<NumberInto> table) const;

 private:
  const nlohmann::json& at(const std::string& key) const;
  nlohmann::json values_ = nlohmann::json::object();
};

}  // namespace datethin::runtime
