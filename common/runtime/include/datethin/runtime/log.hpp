#pragma once
// Structured logs on stderr, one line per event, logfmt style:
//   ts=2026-12-13T20:30:01.123456Z level=info svc=sensor-fusion/fusion-1 msg="..." key=value
// Machines grep the keys; people read the msg.

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace datethin::runtime {

// Creates the process logger for `service`/`instance` at `level` (trace, debug, info, warn,
// error, off) and makes it spdlog's default. Throws std::invalid_argument on an unknown level.
std::shared_ptr<spdlog::logger> init_logging(const std::string& service,
                                             const std::string& instance, const std::string& level);

// Quotes a value for logfmt when it holds spaces, quotes or '='.
std::string quoted(const std::string& value);

// A line a service's logic asks its node to log: the logic holds no logger, its calls return what
// happened and the node writes it (`text` is the whole message, keys included).
struct LogLine {
  enum class Level { debug, info, warn, error };
  Level level = Level::info;
  std::string text;
};

// Writes `line` to `logger` at its level.
void write(spdlog::logger& logger, const LogLine& line);

}  // namespace datethin::runtime
