#include "datethin/motion/typical_trajectory.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace datethin::motion {

namespace {
constexpr double kMaxAbsTimeS = 1e6;
constexpr double kMaxAbsPositionM = 1e3;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

[[noreturn]] void fail(const std::string& source, std::size_t line, const std::string& problem) {
  throw TypicalTrajectoryError(source + ":" + std::to_string(line) + ": " + problem);
}
}  // namespace

bool TypicalTrajectory::is_uniform() const noexcept {
  if (time_s.size() < 3) return true;
  const double mean = duration_s() / static_cast<double>(time_s.size() - 1);
  for (std::size_t i = 1; i < time_s.size(); ++i) {
    if (std::abs((time_s[i] - time_s[i - 1]) - mean) > 1e-6 * mean + 1e-9) return false;
  }
  return true;
}

TypicalTrajectory TypicalTrajectory::resampled_uniform(std::size_t n) const {
  if (n < 2 || time_s.size() < 2)
    throw TypicalTrajectoryError("resampled_uniform: need >= 2 samples");
  TypicalTrajectory out;
  out.time_s.resize(n);
  out.position_m.resize(n);
  const double t0 = time_s.front();
  const double dur = duration_s();
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = dur * static_cast<double>(i) / static_cast<double>(n - 1);
    while (j + 2 < time_s.size() && time_s[j + 1] - t0 < t) ++j;
    const double ta = time_s[j] - t0;
    const double tb = time_s[j + 1] - t0;
    const double u = std::clamp((t - ta) / (tb - ta), 0.0, 1.0);
    out.time_s[i] = t;
    out.position_m[i] = position_m[j] + u * (position_m[j + 1] - position_m[j]);
  }
  out.position_m.back() = position_m.back();  // exact goal
  return out;
}

TypicalTrajectory parse_typical_trajectory(const std::string& csv_text,
                                           const std::string& source_name) {
  std::istringstream in(csv_text);
  std::string line;
  std::size_t line_no = 0;
  bool header_seen = false;
  TypicalTrajectory out;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    if (!header_seen) {
      std::string compact;
      for (char c : t)
        if (c != ' ' && c != '\t') compact += c;
      if (compact != "t,x,y,z")
        fail(source_name, line_no, "expected header 't,x,y,z', found '" + t + "'");
      header_seen = true;
      continue;
    }
    double v[4];
    std::size_t field = 0;
    std::stringstream fields(t);
    std::string cell;
    while (std::getline(fields, cell, ',')) {
      if (field >= 4) fail(source_name, line_no, "more than 4 columns");
      const std::string c = trim(cell);
      char* end = nullptr;
      v[field] = std::strtod(c.c_str(), &end);
      if (c.empty() || end != c.c_str() + c.size())
        fail(source_name, line_no,
             "column " + std::to_string(field + 1) + " is not a number: '" + c + "'");
      if (!std::isfinite(v[field]))
        fail(source_name, line_no, "non-finite value in column " + std::to_string(field + 1));
      // Bounds that keep every difference finite (resampling, DMP fitting) and catch wrong units.
      const double limit = field == 0 ? kMaxAbsTimeS : kMaxAbsPositionM;
      if (std::abs(v[field]) > limit)
        fail(source_name, line_no,
             "column " + std::to_string(field + 1) + " = " + c + " is beyond +-" +
                 std::to_string(static_cast<long long>(limit)) +
                 (field == 0 ? " s" : " m (wrong units?)"));
      ++field;
    }
    if (field != 4)
      fail(source_name, line_no, "expected 4 columns, found " + std::to_string(field));
    if (!out.time_s.empty() && !(v[0] > out.time_s.back()))
      fail(source_name, line_no,
           "time not strictly increasing (" + std::to_string(v[0]) + " after " +
               std::to_string(out.time_s.back()) + ")");
    out.time_s.push_back(v[0]);
    out.position_m.emplace_back(v[1], v[2], v[3]);
  }
  if (!header_seen) fail(source_name, line_no, "empty file (no 't,x,y,z' header)");
  if (out.size() < 3)
    fail(source_name, line_no, "need at least 3 samples, found " + std::to_string(out.size()));
  const double t0 = out.time_s.front();
  for (double& ti : out.time_s) ti -= t0;
  return out;
}

TypicalTrajectory load_typical_trajectory(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw TypicalTrajectoryError(path + ": is a directory, not a typical trajectory");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw TypicalTrajectoryError(path + ": cannot open typical trajectory");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_typical_trajectory(ss.str(), path);
}

}  // namespace datethin::motion
