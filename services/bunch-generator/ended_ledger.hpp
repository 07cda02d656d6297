#pragma once
// The bunches of a batch that have ended, kept on disk so that a restarted generator skips them
// (docs/services.md, Faults and restarts). The TaskOutcomes themselves cannot tell it for a long
// batch: their instances are retired from DDS QosLimits::kOutcomeRetention after publication
// (bounded memory), and the generator's own FAILED outcomes die with its writer.
//
// One line per ended bunch, "<bunch_id> <wall_time_ns>", flushed to the kernel as it is written,
// so a kill -9 loses nothing already recorded. A fresh batch empties the file; a resumed one reads
// the lines written since the batch's first start and appends.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>
#include <string>

namespace datethin::generator {

// Where a generator keeps it unless told (--ended-file): one file per DDS domain and instance, in
// the temporary directory, so parallel stacks (tests) never share one and a restart finds its own.
std::string default_ended_file(std::uint32_t domain_id, const std::string& instance);

class EndedLedger {
 public:
  // Opens (creates) `path`. Without `resume_since_wall_ns` the file is emptied; with it, the
  // bunches recorded at or after that wall time are read (ended()). Throws std::runtime_error
  // naming the file when it cannot be opened; lines that do not parse are counted, not fatal.
  EndedLedger(std::string path, std::optional<std::int64_t> resume_since_wall_ns);

  [[nodiscard]] const std::set<std::uint64_t>& ended() const { return ended_; }
  [[nodiscard]] std::size_t malformed_lines() const { return malformed_lines_; }
  [[nodiscard]] const std::string& path() const { return path_; }

  // Records that `bunch_id` ended. Throws std::runtime_error when the write fails.
  void record(std::uint64_t bunch_id, std::int64_t wall_time_ns);

 private:
  struct Close {
    void operator()(std::FILE* f) const { (void)std::fclose(f); }
  };
  std::string path_;
  std::unique_ptr<std::FILE, Close> file_;
  std::set<std::uint64_t> ended_;
  std::size_t malformed_lines_ = 0;
};

}  // namespace datethin::generator
