// Fuzz target: a service config file. The bytes are the file's text, read through
// ConfigSchema::parse (what ConfigSchema::load does after reading the file) against a schema with
// every key type, bounded and unbounded; an accepted config is read back through every getter.
#include "fuzz_support.hpp"

#include "datethin/runtime/config.hpp"

#include <string>

namespace {
const datethin::runtime::ConfigSchema& schema() {
  static const datethin::runtime::ConfigSchema s = [] {
    datethin::runtime::ConfigSchema c;
    c.number("rate_hz", 10.0, "bounded number", 0.1, 1000.0)
        .number("offset_m", 0.0, "unbounded number")
        .integer("count", 200, "bounded integer", 0, 1e6)
        .integer("seed", 1, "unbounded integer")
        .integer("min_only", 3, "integer with a lower bound", 1)
        .boolean("sway", false, "boolean")
        .string("encoding", "bgr8", "string with choices", {"bgr8", "mono8", "png", "jpeg"})
        .string("name", "", "any string")
        .string_list("topics", {"CameraFrame"}, "string list");
    return c;
  }();
  return s;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using datethin::runtime::ConfigError;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto config = schema().parse(text, "fuzz.json");
    for (const auto& key : schema().keys()) {
      switch (key.type) {
        case datethin::runtime::ConfigType::number:
          (void)config.number(key.name);
          break;
        case datethin::runtime::ConfigType::integer:
          (void)config.integer(key.name);
          break;
        case datethin::runtime::ConfigType::boolean:
          (void)config.boolean(key.name);
          break;
        case datethin::runtime::ConfigType::string:
          (void)config.string(key.name);
          break;
        case datethin::runtime::ConfigType::string_list:
          (void)config.string_list(key.name);
          break;
      }
    }
    datethin::fuzz::note("accepted");
  } catch (const ConfigError& e) {
    datethin::fuzz::note(e.what());
    datethin::fuzz::require(std::string(e.what()).find("fuzz.json") != std::string::npos,
                            "errors name the file");
  }
  return 0;
}
