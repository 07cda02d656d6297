#pragma once
// The recorder's commands. Recording runs as a service (ServiceStatus, counters, clean stop);
// info, play and export work on a file.

#include "datethin/dds/node.hpp"
#include "datethin/mcap/mcap.hpp"

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace datethin::recorder {

struct RecordOptions {
  std::string out;
  std::vector<std::string> topics;  // empty: all
  std::vector<std::string> exclude;
  double duration_s = 0.0;      // 0: until stopped
  double batch_period_s = 0.1;  // one transaction per period: at most this much is lost on kill -9
  double max_queued_mib =
      128.0;  // samples waiting for the disk; beyond it they are dropped, counted
  std::string format = "sqlite";     // sqlite (the default) or mcap
  std::string compression = "zstd";  // mcap chunks: zstd, lz4 or none
};

struct PlayOptions {
  std::string file;
  double rate = 1.0;
  bool loop = false;
  double start_offset_s = 0.0;
  std::vector<std::string> topics;
  std::uint32_t wait_matched = 0;  // per topic, before the first sample
  double wait_timeout_s = 10.0;
};

struct ExportOptions {
  std::string file;
  std::string out;                   // jsonl: a folder; mcap: the file
  std::string format = "jsonl";      // jsonl (JSON lines per topic, frames as PNG) or mcap
  std::string compression = "zstd";  // mcap chunks: zstd, lz4 or none
};

// Topics of the contract selected by --topics / --exclude; throws std::invalid_argument for an
// unknown name.
std::vector<std::string> select_topics(const std::vector<std::string>& topics,
                                       const std::vector<std::string>& exclude);

// The MCAP chunk compression named on the command line (zstd, lz4, none); throws
// std::invalid_argument for another name.
mcap::Compression compression_named(const std::string& name);

int record(dds::ServiceNode& node, const RecordOptions& options);
int info(const std::string& file, std::ostream& out);
int play(const dds::Participant& participant, const PlayOptions& options, std::ostream& log);
int export_recording(const std::string& file, const std::string& out_dir, std::ostream& log);
int export_mcap(const ExportOptions& options, std::ostream& log);

}  // namespace datethin::recorder
