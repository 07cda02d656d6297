#pragma once
// Shared by throw_dataset and throw_movement: the offline throw set-up, a small CSV reader/writer
// and a parallel map over indices (results land in their own slot, so the output does not depend on
// the thread count).

#include "datethin/robot/throw_sim.hpp"

#include <Eigen/Core>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace datethin::throwing {

inline robot::ThrowSimulator make_simulator(const std::string& typical_path) {
  return robot::ThrowSimulator(motion::TdmpPlanner(motion::load_typical_trajectory(typical_path)));
}

inline std::string default_typical() {
  return std::string(DATETHIN_MOTION_DATA_DIR) + "/throw.csv";
}

// Walks the options of a command line: `for (Args a(argc, argv, 1); a.next();) { a.name();
// a.value(); }`.
class Args {
 public:
  Args(int argc, char** argv, int first) : argc_(argc), argv_(argv), i_(first - 1) {}
  bool next() {
    if (++i_ >= argc_) return false;
    name_ = argv_[i_];
    return true;
  }
  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] bool is_help() const { return name_ == "--help" || name_ == "-h"; }
  std::string value() {
    if (i_ + 1 >= argc_) throw std::invalid_argument(name_ + " needs a value");
    return argv_[++i_];
  }

 private:
  int argc_;
  char** argv_;
  int i_;
  std::string name_;
};

// A CSV with a header row of names; numeric cells only.
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  [[nodiscard]] std::size_t column(const std::string& name, const std::string& file) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return i;
    }
    throw std::runtime_error(file + ": no column '" + name + "'");
  }
};

inline std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, sep)) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    out.push_back(cell);
  }
  return out;
}

inline Table read_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Table t;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    if (t.names.empty()) {
      t.names = split(line);
      continue;
    }
    const auto cells = split(line);
    if (cells.size() != t.names.size()) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " +
                               std::to_string(cells.size()) + " cells, header has " +
                               std::to_string(t.names.size()));
    }
    std::vector<double> row;
    for (const auto& c : cells) {
      try {
        row.push_back(std::stod(c));
      } catch (const std::exception&) {
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": not a number: '" + c +
                                 "'");
      }
    }
    t.rows.push_back(std::move(row));
  }
  if (t.names.empty()) throw std::runtime_error(path + ": empty file");
  return t;
}

// Runs f(i) for i in [0, n) on `threads` threads (0: all cores); `progress(done)` from one thread
// at a time.
template <typename F, typename P>
void parallel_for(std::size_t n, unsigned threads, F&& f, P&& progress) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        f(i);
      } catch (...) {
        std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
      const std::size_t d = ++done;
      std::lock_guard lock(progress_mutex);
      progress(d);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace datethin::throwing
