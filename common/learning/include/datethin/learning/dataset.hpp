#pragma once
// Datasets of task/meta parameter tuples, read from CSV files with a header row.
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace datethin::learning {

/// Thrown for unreadable or malformed dataset files; the message names file, line and column.
class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A supervised dataset: one row per tuple. Inputs are task parameters, outputs meta parameters.
struct Dataset {
  std::vector<std::string> input_names;
  std::vector<std::string> output_names;
  Eigen::MatrixXf inputs;   ///< samples x input_names.size()
  Eigen::MatrixXf outputs;  ///< samples x output_names.size()

  [[nodiscard]] Eigen::Index size() const noexcept { return inputs.rows(); }
  /// Rows `indices` as a new dataset (names kept).
  [[nodiscard]] Dataset subset(const std::vector<Eigen::Index>& indices) const;
  /// Inputs and outputs side by side (samples x (in + out)), the tuple the complexity analysis
  /// uses.
  [[nodiscard]] Eigen::MatrixXf tuples() const;
  [[nodiscard]] std::vector<std::string> tuple_names() const;
};

/// A whole CSV file: named numeric columns.
struct CsvTable {
  std::filesystem::path source;
  std::vector<std::string> columns;
  Eigen::MatrixXf values;  ///< rows x columns

  /// Index of a column; throws DatasetError naming the file and the known columns.
  [[nodiscard]] Eigen::Index column_index(const std::string& name) const;
};

/// Reads a comma-separated file with a header row; every cell must be a finite number.
/// Blank lines are skipped; '#' starts a comment line.
[[nodiscard]] CsvTable read_csv(const std::filesystem::path& path);

/// Reads a CSV file and selects input and output columns by name.
[[nodiscard]] Dataset read_dataset(const std::filesystem::path& path,
                                   const std::vector<std::string>& input_columns,
                                   const std::vector<std::string>& output_columns);

/// Writes a dataset as CSV (inputs then outputs), with full float precision.
void write_dataset_csv(const Dataset& data, const std::filesystem::path& path);

/// Splits "FL,LS,WS,AS" into names (trims blanks, rejects empty names).
[[nodiscard]] std::vector<std::string> split_names(const std::string& comma_separated);

}  // namespace datethin::learning
