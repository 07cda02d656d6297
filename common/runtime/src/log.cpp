#include "datethin/runtime/log.hpp"

#include <spdlog/sinks/stdout_sinks.h>

#include <stdexcept>

namespace datethin::runtime {

std::shared_ptr<spdlog::logger> init_logging(const std::string& service,
                                             const std::string& instance,
                                             const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") {
    throw std::invalid_argument("unknown log level '" + level +
                                "' (use trace, debug, info, warn, error or off)");
  }
  // stderr, unbuffered per line, so a launcher that prefixes lines sees them at once.
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(service + "/" + instance, sink);
  logger->set_pattern("ts=%Y-%m-%dT%H:%M:%S.%fZ level=%l svc=%n msg=%v",
                      spdlog::pattern_time_type::utc);
  logger->set_level(parsed);
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(logger);
  return logger;
}

std::string quoted(const std::string& value) {
  if (value.find_first_of(" \"=\t") == std::string::npos && !value.empty()) return value;
  std::string out = "\"";
  for (const char c : value) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void write(spdlog::logger& logger, const LogLine& line) {
  switch (line.level) {
    case LogLine::Level::debug:
      logger.debug("{}", line.text);
      return;
    case LogLine::Level::info:
      logger.info("{}", line.text);
      return;
    case LogLine::Level::warn:
      logger.warn("{}", line.text);
      return;
    case LogLine::Level::error:
      logger.error("{}", line.text);
      return;
  }
}

}  // namespace datethin::runtime
