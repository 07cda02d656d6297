#include "sonar_log.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace datethin::live {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(
        trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

}  // namespace

std::map<std::uint64_t, SonarRow> read_sonar_log(const std::filesystem::path& path,
                                                 double default_error_fraction) {
  std::ifstream in(path);
  if (!in) throw SonarLogError(path.string() + ": cannot open for reading");
  const auto fail = [&path](std::size_t line, const std::string& what) {
    return SonarLogError(path.string() + ":" + std::to_string(line) + ": " + what);
  };
  std::map<std::uint64_t, SonarRow> rows;
  std::vector<std::string> header;
  std::optional<std::size_t> range_col;
  std::optional<std::size_t> load_col;
  std::optional<std::size_t> frame_col;
  std::optional<std::size_t> error_col;
  std::uint64_t row_index = 0;
  std::size_t line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const std::string content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const std::vector<std::string> cells = cells_of(content);
    if (header.empty()) {
      header = cells;
      for (std::size_t c = 0; c < header.size(); ++c) {
        if (header[c] == "range_m") range_col = c;
        if (header[c] == "fruitlet_load") load_col = c;
        if (header[c] == "frame") frame_col = c;
        if (header[c] == "fruitlet_load_error_fraction") error_col = c;
      }
      if (!range_col || !load_col)
        throw fail(line_number, "the header needs the columns range_m and fruitlet_load");
      continue;
    }
    if (cells.size() != header.size()) {
      throw fail(line_number, "expected " + std::to_string(header.size()) + " cells, found " +
                                  std::to_string(cells.size()));
    }
    const auto number = [&](std::size_t c) {
      double v = 0.0;
      const std::string& cell = cells[c];
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (ec != std::errc{} || end != cell.data() + cell.size() || !std::isfinite(v)) {
        throw fail(line_number, "column " + header[c] + ": '" + cell + "' is not a finite number");
      }
      return v;
    };
    ++row_index;
    std::uint64_t frame = row_index;
    if (frame_col) {
      const double f = number(*frame_col);
      if (f < 1.0 || f != std::floor(f) || f > 9e15) {
        throw fail(line_number,
                   "column frame: '" + cells[*frame_col] + "' is not a frame sequence (1, 2, ...)");
      }
      frame = static_cast<std::uint64_t>(f);
    }
    SonarRow row{number(*range_col), number(*load_col),
                 error_col ? number(*error_col) : default_error_fraction};
    if (!rows.emplace(frame, row).second)
      throw fail(line_number, "a second reading for frame " + std::to_string(frame));
  }
  if (header.empty()) throw SonarLogError(path.string() + ": empty file, no header row");
  return rows;
}

}  // namespace datethin::live
