#include "datethin/learning/dataset.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

namespace datethin::learning {
namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

[[noreturn]] void fail(const std::filesystem::path& path, std::size_t line,
                       const std::string& what) {
  throw DatasetError(path.string() + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

Dataset Dataset::subset(const std::vector<Eigen::Index>& indices) const {
  Dataset out{input_names, output_names,
              Eigen::MatrixXf(static_cast<Eigen::Index>(indices.size()), inputs.cols()),
              Eigen::MatrixXf(static_cast<Eigen::Index>(indices.size()), outputs.cols())};
  for (std::size_t i = 0; i < indices.size(); ++i) {
    out.inputs.row(static_cast<Eigen::Index>(i)) = inputs.row(indices[i]);
    out.outputs.row(static_cast<Eigen::Index>(i)) = outputs.row(indices[i]);
  }
  return out;
}

Eigen::MatrixXf Dataset::tuples() const {
  Eigen::MatrixXf all(inputs.rows(), inputs.cols() + outputs.cols());
  all << inputs, outputs;
  return all;
}

std::vector<std::string> Dataset::tuple_names() const {
  auto names = input_names;
  names.insert(names.end(), output_names.begin(), output_names.end());
  return names;
}

Eigen::Index CsvTable::column_index(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<Eigen::Index>(i);
  std::string known;
  for (const auto& c : columns) known += (known.empty() ? "" : ",") + c;
  throw DatasetError(source.string() + ": no column '" + name + "' (columns: " + known + ")");
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw DatasetError(path.string() + ": cannot open for reading");
  CsvTable table;
  table.source = path;
  std::vector<std::vector<float>> rows;
  std::string line;
  std::size_t line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    auto cells = split_cells(content);
    if (!have_header) {
      for (std::size_t c = 0; c < cells.size(); ++c) {
        if (cells[c].empty())
          fail(path, line_number, "header column " + std::to_string(c + 1) + " is empty");
        for (std::size_t p = 0; p < c; ++p)
          if (cells[p] == cells[c])
            fail(path, line_number, "header repeats column '" + cells[c] + "'");
      }
      table.columns = std::move(cells);
      have_header = true;
      continue;
    }
    if (cells.size() != table.columns.size())
      fail(path, line_number,
           "expected " + std::to_string(table.columns.size()) + " cells, found " +
               std::to_string(cells.size()));
    std::vector<float> row(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string& cell = cells[c];
      float value = 0.0F;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (ec != std::errc{} || end != cell.data() + cell.size() || !std::isfinite(value))
        fail(path, line_number,
             "column " + std::to_string(c + 1) + " ('" + table.columns[c] + "'): '" + cell +
                 "' is not a finite number");
      row[c] = value;
    }
    rows.push_back(std::move(row));
  }
  if (!have_header) throw DatasetError(path.string() + ": empty file, no header row");
  table.values.resize(static_cast<Eigen::Index>(rows.size()),
                      static_cast<Eigen::Index>(table.columns.size()));
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c)
      table.values(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
  return table;
}

Dataset read_dataset(const std::filesystem::path& path,
                     const std::vector<std::string>& input_columns,
                     const std::vector<std::string>& output_columns) {
  if (input_columns.empty()) throw DatasetError(path.string() + ": no input columns selected");
  if (output_columns.empty()) throw DatasetError(path.string() + ": no output columns selected");
  const CsvTable table = read_csv(path);
  if (table.values.rows() == 0) throw DatasetError(path.string() + ": header only, no data rows");
  Dataset data{
      input_columns, output_columns,
      Eigen::MatrixXf(table.values.rows(), static_cast<Eigen::Index>(input_columns.size())),
      Eigen::MatrixXf(table.values.rows(), static_cast<Eigen::Index>(output_columns.size()))};
  for (std::size_t i = 0; i < input_columns.size(); ++i)
    data.inputs.col(static_cast<Eigen::Index>(i)) =
        table.values.col(table.column_index(input_columns[i]));
  for (std::size_t i = 0; i < output_columns.size(); ++i)
    data.outputs.col(static_cast<Eigen::Index>(i)) =
        table.values.col(table.column_index(output_columns[i]));
  return data;
}

void write_dataset_csv(const Dataset& data, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw DatasetError(path.string() + ": cannot open for writing");
  const auto names = data.tuple_names();
  for (std::size_t i = 0; i < names.size(); ++i) out << (i ? "," : "") << names[i];
  out << '\n';
  const Eigen::MatrixXf all = data.tuples();
  char buffer[32];
  for (Eigen::Index r = 0; r < all.rows(); ++r) {
    for (Eigen::Index c = 0; c < all.cols(); ++c) {
      const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), all(r, c));
      (void)ec;
      out << (c ? "," : "") << std::string_view(buffer, static_cast<std::size_t>(end - buffer));
    }
    out << '\n';
  }
  if (!out) throw DatasetError(path.string() + ": write failed");
}

std::vector<std::string> split_names(const std::string& comma_separated) {
  std::vector<std::string> names = split_cells(comma_separated);
  for (const auto& n : names)
    if (n.empty()) throw DatasetError("column list '" + comma_separated + "' has an empty name");
  return names;
}

}  // namespace datethin::learning
