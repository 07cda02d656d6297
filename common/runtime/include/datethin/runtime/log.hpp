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

}  // namespace datethin::runtime
