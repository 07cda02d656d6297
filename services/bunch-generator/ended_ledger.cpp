#include "ended_ledger.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace datethin::generator {

namespace {
std::runtime_error ledger_error(const std::string& path, const std::string& what) {
  return std::runtime_error("ended-bunches file " + path + ": " + what + " (" +
                            std::strerror(errno) + ")");
}
}  // namespace

std::string default_ended_file(std::uint32_t domain_id, const std::string& instance) {
  return (std::filesystem::temp_directory_path() /
          ("datethin-" + instance + "-domain" + std::to_string(domain_id) + ".ended"))
      .string();
}

EndedLedger::EndedLedger(std::string path, std::optional<std::int64_t> resume_since_wall_ns)
    : path_(std::move(path)) {
  bool last_line_cut = false;
  if (resume_since_wall_ns) {
    std::ifstream in(path_);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::uint64_t id = 0;
      std::int64_t wall_ns = 0;
      std::string rest;
      // A last line without its newline was cut by a kill mid-write: its numbers may be cut too.
      const bool cut = in.eof();
      last_line_cut = cut;
      if (cut || !(fields >> id >> wall_ns) || (fields >> rest) || id == 0) {
        ++malformed_lines_;
        continue;
      }
      if (wall_ns >= *resume_since_wall_ns) ended_.insert(id);
    }
  }
  file_.reset(std::fopen(path_.c_str(), resume_since_wall_ns ? "a" : "w"));
  if (!file_) throw ledger_error(path_, "cannot open for writing");
  // The next record starts on a line of its own, not glued to the cut one.
  if (last_line_cut && std::fputc('\n', file_.get()) == EOF)
    throw ledger_error(path_, "write failed");
}

void EndedLedger::record(std::uint64_t bunch_id, std::int64_t wall_time_ns) {
  ended_.insert(bunch_id);
  if (std::fprintf(file_.get(), "%" PRIu64 " %" PRId64 "\n", bunch_id, wall_time_ns) < 0 ||
      std::fflush(file_.get()) != 0) {
    throw ledger_error(path_, "write failed");
  }
}

}  // namespace datethin::generator
