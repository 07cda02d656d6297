#pragma once
// The report folder: pictures (camera frames with the detected rectangle, bundling point, planned
// and achieved cut point drawn on them; planned against executed paths; error histograms;
// latency per stage) and one static HTML page that shows them with the summary.
#include "chain.hpp"
#include "run_data.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace datethin::report {

struct Figure {
  std::string file;  // relative to the report folder
  std::string caption;
};

// Pixel of a base-frame point in an example frame (pinhole, the frame's intrinsics and pose);
// nullopt behind the camera.
[[nodiscard]] std::optional<Eigen::Vector2d> project(const ExampleFrame& frame,
                                                     const Eigen::Vector3d& point_base_m);

// One PNG per example frame: perception re-run on the frame with its sonar range (the same library
// call as sensor-fusion) and drawn by vision::draw_result, plus the bundling point sensor-fusion
// published (blue circle), the planned goal of MetaParameters (yellow cross) and the arm's cut
// position (red circle), projected through the frame's camera.
[[nodiscard]] std::vector<Figure> draw_frames(const RunData& run, const std::filesystem::path& dir);

// Histograms, latency per stage and planned vs executed paths, drawn by gnuplot (`gnuplot` is the
// program to run). Data and the script go to dir/plots/. Throws std::runtime_error when gnuplot
// fails.
[[nodiscard]] std::vector<Figure> plot_figures(const RunData& run, const ChainSummary& summary,
                                               const std::filesystem::path& dir,
                                               const std::string& gnuplot);

// Swaying bunches: distance from the arm's cut position to the moving target, i.e. the true goal
// (true bundling point + true L along the hanging direction, rest pose) moved by the bunch's sway
// to the time of the cut (cut_source_ns: the executed tool path's closest point to the cut
// position, else the outcome's source time). In mm, one per DONE task of a swaying bunch.
[[nodiscard]] std::vector<double> moving_target_errors_mm(const RunData& run);

// index.html with the summary text and the figures.
void write_page(const std::filesystem::path& dir, const ChainSummary& summary,
                const std::vector<Figure>& figures, const std::string& recording_path,
                const std::string& summary_text, const std::vector<double>& moving_errors_mm);

}  // namespace datethin::report
