// datethin-learn: the offline learning workbench. Trains the models meta-mapper serves (a
// grid-searched MLP or kernel regression from a CSV of task parameters), evaluates them against the
// fixed-length predictor, predicts with them, and analyses a dataset's complexity (PCA, LLE, with
// gnuplot figures). No DDS: it reads and writes files only.
#include "commands.hpp"

#include "datethin/runtime/options.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{
      "The offline learning workbench: train, evaluate, predict and analyze the models meta-mapper "
      "serves (docs/learning.md)",
      "datethin-learn"};
  datethin::runtime::add_program_info(app);
  datethin::learn::Commands commands;
  commands.add_to(app, argc, argv);
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? datethin::runtime::kExitOk : datethin::runtime::kExitUsage;
  }
  return commands.run(std::cout, std::cerr).value_or(datethin::runtime::kExitUsage);
}
