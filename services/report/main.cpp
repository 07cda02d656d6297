// datethin-report: the main job's summary and report folder from a recording.
#include "chain.hpp"
#include "report_page.hpp"
#include "run_data.hpp"

#include "datethin/recording/recording.hpp"
#include "datethin/runtime/memory.hpp"
#include "datethin/runtime/options.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>

using namespace datethin;

int main(int argc, char** argv) {
  (void)runtime::reuse_freed_memory_for_large_buffers();  // decodes and draws whole frames
  CLI::App app{
      "Summary and report of a main-job recording: bunches completed / rejected, latency per "
      "stage, "
      "throughput, remaining-length MSAE against BunchTruth, movement error, fruits left; an HTML "
      "page "
      "with pictures",
      "datethin-report"};
  runtime::add_program_info(app);
  std::string recording_path, out_dir, gnuplot = "gnuplot";
  bool no_plots = false, exactly_once = false;
  app.add_option("recording", recording_path, "recording file (recorder record --out)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "report folder (created): index.html, PNGs, summary.json")
      ->required();
  app.add_option("--gnuplot", gnuplot, "gnuplot program for the plots");
  app.add_flag("--no-plots", no_plots, "frames only, no gnuplot figures");
  app.add_flag(
      "--exactly-once", exactly_once,
      "exit 3 when a bunch has no TaskOutcome or a task more than one (after writing the report)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? runtime::kExitOk : runtime::kExitUsage;
  }
  try {
    std::cerr << "datethin-report: reading " << recording_path << "\n";
    const report::RunData run = report::read_run(recording_path);
    const report::ChainSummary summary = run.book.summarize();
    const std::string text = report::format_summary(summary);
    std::cout << text << std::flush;

    const std::filesystem::path dir(out_dir);
    std::filesystem::create_directories(dir);
    std::cerr << "datethin-report: drawing " << run.frames.size() << " frames\n";
    auto figures = report::draw_frames(run, dir);
    if (!no_plots) {
      std::cerr << "datethin-report: plotting with " << gnuplot << "\n";
      auto plots = report::plot_figures(run, summary, dir, gnuplot);
      figures.insert(figures.end(), plots.begin(), plots.end());
    }
    const auto moving = report::moving_target_errors_mm(run);
    report::write_page(dir, summary, figures, std::filesystem::absolute(recording_path).string(),
                       text, moving);
    nlohmann::json j = summary.to_json();
    j["recording"] = std::filesystem::absolute(recording_path).string();
    j["samples_per_topic"] = run.samples_per_topic;
    j["undecodable_samples"] = run.undecodable;
    if (run.last_trajectory_wall_ns > run.first_frame_wall_ns && !run.planned_tasks.empty()) {
      const double span_s =
          static_cast<double>(run.last_trajectory_wall_ns - run.first_frame_wall_ns) * 1e-9;
      j["planned_tasks"] = run.planned_tasks.size();
      j["plan_throughput_tasks_per_s"] = static_cast<double>(run.planned_tasks.size()) / span_s;
    }
    for (const auto& [topic, ms] : run.transit_to_recorder_ms) {
      j["transit_to_recorder_ms"][topic] = report::distribution(ms).to_json();
    }
    if (!moving.empty()) j["moving_target_error_mm"] = report::distribution(moving).to_json();
    std::ofstream(dir / "summary.json") << j.dump(2) << "\n";
    std::cout << "report             " << std::filesystem::absolute(dir / "index.html").string()
              << "\n"
              << "recording          " << std::filesystem::absolute(recording_path).string()
              << "\n";
    if (exactly_once && (summary.missing > 0 || summary.duplicates > 0)) return 3;
    return runtime::kExitOk;
  } catch (const std::exception& e) {
    std::cerr << "datethin-report: " << e.what() << "\n";
    return runtime::kExitFailure;
  }
}
