#include "commands.hpp"

#include "mapping.hpp"  // unit_for: the units the service reads models with

#include "datethin/learning/complexity.hpp"
#include "datethin/learning/dataset.hpp"
#include "datethin/learning/grid_search.hpp"
#include "datethin/learning/kernel_regression.hpp"
#include "datethin/learning/metrics.hpp"
#include "datethin/learning/model_file.hpp"
#include "datethin/learning/plot.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace datethin::learn {

namespace dl = datethin::learning;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A column list given on the command line: an empty name is a usage error, not a file error.
std::vector<std::string> names_option(const std::string& option, const std::string& value) {
  try {
    return dl::split_names(value);
  } catch (const dl::DatasetError& e) {
    throw UsageError(option + ": " + e.what());
  }
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string join_command_line(int argc, char** argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (i == 0) a = fs::path(a).filename().string();  // the program, not where it was built
    if (a.find_first_of(" \t\"'") != std::string::npos) a = "'" + a + "'";
    out += (i ? " " : "") + a;
  }
  return out;
}

// Metrics of `model` on rows `indices` of `data`, beside the trivial predictor (training mean).
json validation_metrics(const dl::Model& model, const dl::Dataset& data,
                        const std::vector<Eigen::Index>& indices) {
  if (indices.empty()) return {{"split", "validation"}, {"note", "no validation samples"}};
  const dl::Dataset part = data.subset(indices);
  try {
    json j = dl::evaluate_model(model, part).to_json();
    j["split"] = "validation";
    return j;
  } catch (const std::domain_error& e) {  // MSAE is undefined when a true value is zero
    return {{"split", "validation"}, {"error", e.what()}};
  }
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace

namespace {

// The task the model is for, from --task or else from its outputs; refuses options it cannot use.
std::string checked_task(const TrainOptions& o, const std::vector<std::string>& outputs) {
  const std::string task =
      !o.task.empty() ? o.task : (contains(outputs, "L") ? "thinning" : "throwing");
  if (task != "thinning" && task != "throwing")
    throw UsageError("--task must be thinning or throwing, not '" + task + "'");
  if (task == "thinning") {
    if (!o.whorl || !o.epoch) throw UsageError("a thinning model needs --whorl and --epoch (1..3)");
    if (*o.whorl < 1 || *o.whorl > 3 || *o.epoch < 1 || *o.epoch > 3)
      throw UsageError("--whorl and --epoch must be 1..3");
  } else if (o.whorl || o.epoch) {
    throw UsageError("a throwing model has no whorl or epoch");
  }
  if (o.method != "mlp" && o.method != "kernel" && o.method != "kernel-ridge") {
    throw UsageError("--method must be mlp, kernel or kernel-ridge, not '" + o.method + "'");
  }
  if (!(o.validation_fraction > 0.0F && o.validation_fraction < 1.0F)) {
    throw UsageError("--validation-fraction must lie in (0, 1)");
  }
  return task;
}

dl::GridSpec grid_for(const TrainOptions& o, const std::string& task) {
  try {
    return dl::grid_preset(o.grid.empty() ? task : o.grid);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--grid: ") + e.what());
  }
}

dl::ModelHeader train_header(const TrainOptions& o, const std::string& task,
                             const std::vector<std::string>& inputs,
                             const std::vector<std::string>& outputs, const dl::Dataset& data) {
  dl::ModelHeader header;
  header.task = task;
  if (task == "thinning") {
    header.whorl = *o.whorl;
    header.epoch = *o.epoch;
  }
  for (const auto& n : inputs) header.inputs.push_back({n, mapper::unit_for(n)});
  for (const auto& n : outputs) header.outputs.push_back({n, mapper::unit_for(n)});
  header.command = o.command_line;
  header.training = dl::summarise_training_data(data);
  header.training.data_file = fs::path(o.data).filename().string();
  header.training.seed = o.seed;
  return header;
}

json grid_table(const std::vector<dl::GridResult>& results) {
  json table = json::array();
  for (const auto& r : results) {
    table.push_back({{"hidden_layers", r.hyperparameters.hidden_layers},
                     {"neurons", r.hyperparameters.neurons},
                     {"learning_rate", static_cast<double>(r.hyperparameters.learning_rate)},
                     {"validation_mae", static_cast<double>(r.history.best_validation_mae)},
                     {"epochs_run", r.history.epochs_run},
                     {"best_epoch", r.history.best_epoch}});
  }
  return table;
}

// The best MLP of the grid; `validation` gets the rows it was validated on.
dl::Model train_mlp(const TrainOptions& o, const dl::Dataset& data, const dl::GridSpec& grid,
                    dl::ModelHeader header, std::vector<Eigen::Index>& validation,
                    std::ostream& progress) {
  dl::TrainingOptions options;
  options.validation_fraction = o.validation_fraction;
  options.max_epochs = o.max_epochs;
  options.patience = o.patience;
  progress << "datethin-learn train: " << data.size() << " tuples from " << o.data << ", grid '"
           << grid.name << "' (" << grid.points().size() << " configurations), seed " << o.seed
           << ", " << o.threads << " threads\n";
  const auto outcome =
      dl::grid_search(data, grid, options, o.seed, o.threads, [&](const dl::GridProgress& p) {
        char line[256];
        std::snprintf(
            line, sizeof line,
            "[%zu/%zu] layers %d neurons %d lr %g: validation MAE %.5f (normalised), epochs %d "
            "(best %d), %.2f s\n",
            p.completed, p.total, p.hyperparameters.hidden_layers, p.hyperparameters.neurons,
            static_cast<double>(p.hyperparameters.learning_rate),
            static_cast<double>(p.validation_mae), p.epochs_run, p.best_epoch, p.seconds);
        progress << line << std::flush;
      });
  validation = outcome.best.split.validation;
  const auto& best = outcome.results[outcome.best_index];
  header.training.details = {
      {"method", "mlp"},
      {"grid", grid.name},
      {"best_index", outcome.best_index},
      {"learning_rate", static_cast<double>(best.hyperparameters.learning_rate)},
      {"epochs_run", outcome.best.history.epochs_run},
      {"best_epoch", outcome.best.history.best_epoch},
      {"validation_fraction", static_cast<double>(o.validation_fraction)},
      {"configurations", grid_table(outcome.results)}};
  return dl::Model(std::move(header), outcome.best.model);
}

// Kernel methods choose their bandwidth by leave-one-out on the part they are fitted on; the
// validation split is held out like the MLP's so the stored metrics mean the same thing.
dl::Model train_kernel(const TrainOptions& o, const dl::Dataset& data, dl::ModelHeader header,
                       std::vector<Eigen::Index>& validation, std::ostream& progress) {
  const auto split = dl::split_for_validation(data.size(), o.validation_fraction, o.seed);
  validation = split.validation;
  const dl::Dataset fit_part = data.subset(split.training);
  dl::KernelFitReport report;
  const bool ridge = o.method == "kernel-ridge";
  progress << "datethin-learn train: " << (ridge ? "kernel ridge" : "Nadaraya-Watson") << " on "
           << fit_part.size() << " of " << data.size() << " tuples from " << o.data << "\n";
  dl::KernelRegressor k = ridge ? dl::fit_kernel_ridge(fit_part, {}, &report)
                                : dl::fit_nadaraya_watson(fit_part, {}, &report);
  progress << "bandwidth " << report.bandwidth << " ridge " << report.ridge
           << ": leave-one-out MAE " << report.best_mae << " (normalised)\n";
  header.training.details = {{"method", dl::to_string(k.method)},
                             {"bandwidth", static_cast<double>(report.bandwidth)},
                             {"ridge", static_cast<double>(report.ridge)},
                             {"loo_mae", report.best_mae},
                             {"fitted_samples", fit_part.size()},
                             {"validation_fraction", static_cast<double>(o.validation_fraction)}};
  return dl::Model(std::move(header), std::move(k));
}

}  // namespace

int train(const TrainOptions& o, std::ostream& progress) {
  const auto inputs = names_option("--inputs", o.inputs);
  const auto outputs = names_option("--outputs", o.outputs);
  const std::string task = checked_task(o, outputs);
  const dl::GridSpec grid = grid_for(o, task);

  const dl::Dataset data = dl::read_dataset(o.data, inputs, outputs);
  if (data.size() < 4)
    throw std::runtime_error(o.data + ": " + std::to_string(data.size()) +
                             " rows, training needs at least 4");

  dl::ModelHeader header = train_header(o, task, inputs, outputs, data);
  std::vector<Eigen::Index> validation;
  dl::Model model = o.method == "mlp"
                        ? train_mlp(o, data, grid, std::move(header), validation, progress)
                        : train_kernel(o, data, std::move(header), validation, progress);
  model.header().training.validation_samples = static_cast<Eigen::Index>(validation.size());
  model.header().metrics = validation_metrics(model, data, validation);
  if (const auto parent = fs::path(o.out).parent_path(); !parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);  // a failure shows as save_model's error naming the file
  }
  dl::save_model(model, o.out);
  progress << "wrote " << o.out << " and " << dl::weights_path_for(o.out).string()
           << "; validation metrics " << model.header().metrics.dump() << "\n";
  return 0;
}

int evaluate(const EvaluateOptions& o, std::ostream& out) {
  const dl::Model model = dl::load_model(o.model);
  std::vector<std::string> in, outp;
  for (const auto& v : model.header().inputs) in.push_back(v.name);
  for (const auto& v : model.header().outputs) outp.push_back(v.name);
  const dl::Dataset test = dl::read_dataset(o.data, in, outp);
  if (test.size() == 0) throw std::runtime_error(o.data + ": no rows to evaluate");
  json j;
  try {
    j = dl::evaluate_model(model, test).to_json();
  } catch (const std::domain_error& e) {
    throw std::runtime_error(o.data + ": " + e.what());
  }
  j["model"] = o.model;
  j["data"] = o.data;
  out << j.dump(2) << "\n";
  return 0;
}

int predict(const PredictOptions& o, std::ostream& out) {
  const dl::Model model = dl::load_model(o.model);
  const dl::CsvTable table = dl::read_csv(o.data);
  const auto& h = model.header();
  Eigen::MatrixXf x(table.values.rows(), static_cast<Eigen::Index>(h.inputs.size()));
  for (std::size_t i = 0; i < h.inputs.size(); ++i) {
    x.col(static_cast<Eigen::Index>(i)) = table.values.col(table.column_index(h.inputs[i].name));
  }
  const Eigen::MatrixXf y = model.predict(x);
  std::ostringstream csv;
  csv << std::setprecision(9);
  for (const auto& v : h.inputs) csv << v.name << ",";
  for (const auto& v : h.outputs) csv << v.name << ",";
  csv << "in_domain\n";
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    for (Eigen::Index c = 0; c < x.cols(); ++c) csv << x(r, c) << ",";
    for (Eigen::Index c = 0; c < y.cols(); ++c) csv << y(r, c) << ",";
    csv << (model.in_domain(x.row(r)) ? 1 : 0) << "\n";
  }
  if (o.out.empty()) {
    out << csv.str();
  } else {
    write_text(o.out, csv.str());
  }
  return 0;
}

namespace {

// The PCA and LLE results as CSV tables in `dir`.
void write_analysis_tables(const dl::PcaResult& pca, const dl::LleResult& lle,
                           const std::vector<std::string>& columns, Eigen::Index samples,
                           const fs::path& dir) {
  std::ostringstream variance, loadings, scores, embedding;
  variance << "component,explained_variance,ratio,cumulative_ratio\n" << std::setprecision(9);
  for (Eigen::Index k = 0; k < pca.explained_variance.size(); ++k) {
    variance << k + 1 << "," << pca.explained_variance(k) << "," << pca.explained_variance_ratio(k)
             << "," << pca.cumulative_variance_ratio(k) << "\n";
  }
  loadings << "component" << std::setprecision(9);
  for (const auto& c : columns) loadings << "," << c;
  loadings << "\n";
  for (Eigen::Index k = 0; k < pca.loadings.rows(); ++k) {
    loadings << k + 1;
    for (Eigen::Index c = 0; c < pca.loadings.cols(); ++c) loadings << "," << pca.loadings(k, c);
    loadings << "\n";
  }
  scores << "pc1,pc2,pc3\n" << std::setprecision(9);
  embedding << "lle1,lle2,lle3\n" << std::setprecision(9);
  for (Eigen::Index r = 0; r < samples; ++r) {
    scores << pca.scores(r, 0) << "," << pca.scores(r, 1) << "," << pca.scores(r, 2) << "\n";
    embedding << lle.embedding(r, 0) << "," << lle.embedding(r, 1) << "," << lle.embedding(r, 2)
              << "\n";
  }
  write_text(dir / "pca_variance.csv", variance.str());
  write_text(dir / "pca_loadings.csv", loadings.str());
  write_text(dir / "pca_scores.csv", scores.str());
  write_text(dir / "lle_embedding.csv", embedding.str());
}

// Thesis figures 11, 12, 13 and 15 with gnuplot: per plot the data, the script and the PNG.
std::vector<dl::PlotFiles> write_analysis_plots(const dl::PcaResult& pca, const dl::LleResult& lle,
                                                int neighbours, const fs::path& dir) {
  return {
      dl::write_variance_plot(pca, dir, "pca_variance", "PCA: explained and cumulative variance"),
      dl::write_loadings_plot(pca, dir, "pca_loadings", 0, "PCA: loadings per parameter"),
      dl::write_scatter3d_plot(pca.scores.leftCols(3), dir, "pca_scatter3d",
                               "PCA: scores on the first three components", {"PC1", "PC2", "PC3"}),
      dl::write_scatter3d_plot(lle.embedding.leftCols(3), dir, "lle_scatter3d",
                               "LLE: 3-D embedding (k = " + std::to_string(neighbours) + ")",
                               {"LLE1", "LLE2", "LLE3"})};
}

json analysis_summary(const AnalyzeOptions& o, const std::vector<std::string>& columns,
                      Eigen::Index samples, const dl::PcaResult& pca, const dl::LleResult& lle,
                      const std::vector<dl::PlotFiles>& plots) {
  json plot_files = json::array();
  for (const auto& p : plots) {
    plot_files.push_back(p.data.filename().string());
    plot_files.push_back(p.script.filename().string());
    plot_files.push_back(p.png.filename().string());
  }
  return {
      {"data", o.data},
      {"samples", samples},
      {"columns", columns},
      {"pca", pca.to_json()},
      {"components_for_95_percent", pca.components_for(0.95)},
      {"lle",
       {{"neighbours", o.neighbours},
        {"dimensions", 3},
        {"reconstruction_error", lle.reconstruction_error},
        {"embedding_cost", lle.embedding_cost}}},
      {"files", {"pca_variance.csv", "pca_loadings.csv", "pca_scores.csv", "lle_embedding.csv"}},
      {"plots", plot_files}};
}

}  // namespace

int analyze(const AnalyzeOptions& o, std::ostream& progress) {
  const dl::CsvTable table = dl::read_csv(o.data);
  const std::vector<std::string> columns =
      o.columns.empty() ? table.columns : names_option("--columns", o.columns);
  if (columns.size() < 3) throw UsageError("--columns: the 3-D plots need at least 3 columns");
  Eigen::MatrixXf tuples(table.values.rows(), static_cast<Eigen::Index>(columns.size()));
  for (std::size_t i = 0; i < columns.size(); ++i) {
    tuples.col(static_cast<Eigen::Index>(i)) = table.values.col(table.column_index(columns[i]));
  }
  if (tuples.rows() <= o.neighbours) {
    throw std::runtime_error(o.data + ": " + std::to_string(tuples.rows()) + " rows, LLE with " +
                             std::to_string(o.neighbours) + " neighbours needs more");
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw std::runtime_error(o.out + ": cannot create the output folder: " + ec.message());
  const fs::path dir(o.out);

  const dl::PcaResult pca = dl::principal_components(tuples, columns);
  dl::LleOptions lle_options;
  lle_options.neighbours = o.neighbours;
  const dl::LleResult lle = dl::locally_linear_embedding(tuples, lle_options);
  write_analysis_tables(pca, lle, columns, tuples.rows(), dir);
  const std::vector<dl::PlotFiles> plots = write_analysis_plots(pca, lle, o.neighbours, dir);
  const json summary = analysis_summary(o, columns, tuples.rows(), pca, lle, plots);
  write_text(dir / "summary.json", summary.dump(2) + "\n");
  // Render last, so a missing gnuplot still leaves every table, the summary and the scripts.
  if (!dl::find_gnuplot()) {
    throw std::runtime_error(
        "gnuplot is not on PATH (Debian package gnuplot-nox, deploy/install-deps.sh): wrote the "
        "tables, summary.json and the plot data and scripts in " +
        o.out + "; the PNGs need `gnuplot NAME.gp` there");
  }
  for (const auto& p : plots) dl::render_plot(p);
  progress << "datethin-learn analyze: " << tuples.rows() << " tuples of " << columns.size()
           << " columns; " << pca.components_for(0.95)
           << " components explain 95 % of the variance; LLE reconstruction error "
           << lle.reconstruction_error << "; wrote " << o.out
           << "/summary.json and 4 plots (gnuplot scripts beside them)\n";
  return 0;
}

void Commands::add_to(CLI::App& app, int argc, char** argv) {
  app.require_subcommand(0, 1);
  train_.command_line = join_command_line(argc, argv);
  train_cmd_ = app.add_subcommand(
      "train", "train a model (grid-searched MLP or kernel regression) from a CSV file");
  train_cmd_->add_option("--data", train_.data, "training CSV (header row)")->required();
  train_cmd_
      ->add_option("--inputs", train_.inputs,
                   "input columns, e.g. FL,LS,WS,AS,FD (or FL,LS,WS,AS: the thesis mapping)")
      ->required();
  train_cmd_->add_option("--outputs", train_.outputs, "output columns, e.g. L")->required();
  train_cmd_
      ->add_option("--out", train_.out,
                   "model header to write (NAME.json, weights in NAME.weights.bin)")
      ->required();
  train_cmd_->add_option(
      "--grid", train_.grid,
      "grid preset: thinning, thinning-small, throwing or quick (default: the task's)");
  train_cmd_->add_option("--method", train_.method,
                         "mlp, kernel (Nadaraya-Watson) or kernel-ridge");
  train_cmd_->add_option("--task", train_.task,
                         "thinning or throwing (default: thinning when the outputs include L)");
  train_cmd_->add_option("--whorl", train_.whorl, "whorl 1..3 (thinning)");
  train_cmd_->add_option("--epoch", train_.epoch, "season epoch 1..3 (thinning)");
  train_cmd_->add_option("--seed", train_.seed, "seed of every random draw");
  train_cmd_->add_option("--threads", train_.threads,
                         "grid configurations trained in parallel (0 = all cores)");
  train_cmd_->add_option("--validation-fraction", train_.validation_fraction,
                         "share held out for early stopping and metrics");
  train_cmd_->add_option("--max-epochs", train_.max_epochs, "epochs at most per configuration")
      ->check(CLI::PositiveNumber);
  train_cmd_->add_option("--patience", train_.patience, "early-stopping patience in epochs")
      ->check(CLI::PositiveNumber);

  evaluate_cmd_ = app.add_subcommand(
      "evaluate", "print JSON metrics of a model on a test CSV, beside the trivial predictor");
  evaluate_cmd_->add_option("--model", evaluate_.model, "model header (.json)")->required();
  evaluate_cmd_
      ->add_option("--data", evaluate_.data, "test CSV with the model's input and output columns")
      ->required();

  predict_cmd_ =
      app.add_subcommand("predict", "predict the model's outputs for every row of a CSV");
  predict_cmd_->add_option("--model", predict_.model, "model header (.json)")->required();
  predict_cmd_->add_option("--data", predict_.data, "CSV with the model's input columns")
      ->required();
  predict_cmd_->add_option("--out", predict_.out, "CSV to write (default: stdout)");

  analyze_cmd_ =
      app.add_subcommand("analyze", "dataset complexity: PCA and LLE as JSON/CSV and PNG plots");
  analyze_cmd_->add_option("--data", analyze_.data, "CSV of tuples")->required();
  analyze_cmd_->add_option("--columns", analyze_.columns,
                           "columns to analyse (default: all), e.g. FL,LS,WS,AS,L");
  analyze_cmd_->add_option("--out", analyze_.out, "output folder")->required();
  analyze_cmd_->add_option("--neighbours", analyze_.neighbours, "LLE neighbours k")
      ->check(CLI::PositiveNumber);
}

std::optional<std::string> Commands::chosen() const {
  for (const CLI::App* cmd : {train_cmd_, evaluate_cmd_, predict_cmd_, analyze_cmd_}) {
    if (cmd != nullptr && *cmd) return cmd->get_name();
  }
  return std::nullopt;
}

std::optional<int> Commands::run(std::ostream& out, std::ostream& err) const {
  const std::optional<std::string> name = chosen();
  if (!name) return std::nullopt;
  try {
    if (*name == "train") return train(train_, err);
    if (*name == "evaluate") return evaluate(evaluate_, out);
    if (*name == "predict") return predict(predict_, out);
    return analyze(analyze_, err);
  } catch (const UsageError& e) {
    err << program_ << " " << *name << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {  // files: DatasetError and ModelFileError name the file
    err << program_ << " " << *name << ": " << e.what() << "\n";
    return 1;
  }
}

}  // namespace datethin::learn
