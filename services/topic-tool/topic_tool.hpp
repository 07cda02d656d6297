#pragma once
// The topic tool's commands, over the type-erased topic registry and the raw endpoints.

#include "datethin/dds/entity.hpp"

#include <cstdint>
#include <iosfwd>
#include <string>

namespace datethin::topic_tool {

struct EchoOptions {
  std::string topic;
  std::uint64_t count = 0;  // 0: until interrupted or timeout
  double timeout_s = 0.0;   // 0: none
  bool show_bytes = false;  // octet sequences (image bytes) are elided unless asked for
};

struct PubOptions {
  std::string topic;
  std::string json;
  std::uint64_t count = 1;
  double rate_hz = 10.0;
  std::uint32_t wait_matched = 0;  // wait for this many readers before the first write
  double timeout_s = 10.0;         // for the matched wait
  double linger_s = 1.0;           // keep the writer alive so reliable data is delivered
};

struct HzOptions {
  std::string topic;
  double duration_s = 0.0;  // 0: until interrupted
};

int list(const dds::Participant& participant, double wait_s, std::ostream& out);
int echo(const dds::Participant& participant, const EchoOptions& options, std::ostream& out);
int pub(const dds::Participant& participant, const PubOptions& options, std::ostream& err);
int hz(const dds::Participant& participant, const HzOptions& options, std::ostream& out);

}  // namespace datethin::topic_tool
