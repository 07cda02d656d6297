#pragma once
// The offline learning workbench, datethin-learn (no DDS): train, evaluate, predict, analyze.
// Each returns the process exit code: 0 ok, 1 a file could not be read or written or the work
// failed (the message names the file and the problem), 2 a bad command line.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>

namespace datethin::learn {

struct TrainOptions {
  std::string data, inputs, outputs, out;
  std::string grid;  // empty: the task's preset
  std::string method = "mlp";
  std::string task;  // empty: thinning when the outputs include L, else throwing
  std::optional<int> whorl, epoch;
  std::uint64_t seed = 1;
  unsigned threads = 2;
  float validation_fraction = 0.2F;
  int max_epochs = 1000;
  int patience = 50;
  std::string command_line;  // recorded in the model header
};

struct EvaluateOptions {
  std::string model, data;
};

struct PredictOptions {
  std::string model, data, out;
};

struct AnalyzeOptions {
  std::string data, columns, out;
  int neighbours = 12;
};

// Thrown for a bad command line detected after parsing (exit 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

int train(const TrainOptions& o, std::ostream& progress);
int evaluate(const EvaluateOptions& o, std::ostream& out);
int predict(const PredictOptions& o, std::ostream& out);
int analyze(const AnalyzeOptions& o, std::ostream& progress);

// The subcommands on `app`; `run()` runs the chosen one (nullopt: none chosen). `program` names
// the program in messages ("datethin-learn train: ...").
class Commands {
 public:
  explicit Commands(std::string program = "datethin-learn") : program_(std::move(program)) {}
  void add_to(CLI::App& app, int argc, char** argv);
  // The subcommand chosen on the command line, if any.
  [[nodiscard]] std::optional<std::string> chosen() const;
  std::optional<int> run(std::ostream& out, std::ostream& err) const;

 private:
  std::string program_;
  TrainOptions train_;
  EvaluateOptions evaluate_;
  PredictOptions predict_;
  AnalyzeOptions analyze_;
  std::string validation_fraction_text_;
  CLI::App* train_cmd_ = nullptr;
  CLI::App* evaluate_cmd_ = nullptr;
  CLI::App* predict_cmd_ = nullptr;
  CLI::App* analyze_cmd_ = nullptr;
};

}  // namespace datethin::learn
