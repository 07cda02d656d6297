#pragma once
// Plots of the complexity analysis (thesis figures 11-13 and 15) with gnuplot (Debian's
// gnuplot-nox, pngcairo terminal). Every figure is three files in one folder: STEM.dat (the
// numbers), STEM.gp (the script, which names its files relative to the folder) and STEM.png, so a
// user re-plots or restyles with `cd DIR && gnuplot STEM.gp`. The write_* functions write the data
// and the script (no gnuplot needed); render_plot runs gnuplot on PATH (find_gnuplot) to make the
// PNG.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "datethin/learning/complexity.hpp"

namespace datethin::learning {

/// A plot's files: data, gnuplot script, and the PNG the script writes.
struct PlotFiles {
  std::filesystem::path data;
  std::filesystem::path script;
  std::filesystem::path png;
};

/// Thrown when gnuplot is missing or fails; the message names the script and carries gnuplot's
/// output.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The gnuplot executable found on PATH, if any.
[[nodiscard]] std::optional<std::filesystem::path> find_gnuplot();

/// Figure 11 / 15A: explained variance share per component (bars), cumulative share (line), 95 %
/// level.
PlotFiles write_variance_plot(const PcaResult& pca, const std::filesystem::path& dir,
                              const std::string& stem = "pca_variance",
                              const std::string& title = "PCA explained variance");

/// Figure 12 / 15B: weight of each parameter in each of the first `components` components
/// (clustered bars; 0 = all).
PlotFiles write_loadings_plot(const PcaResult& pca, const std::filesystem::path& dir,
                              const std::string& stem = "pca_loadings", int components = 0,
                              const std::string& title = "PCA loadings");

/// Figures 13 / 15C-D: 3-D scatter of the first three columns of `points` (at least 3 columns, else
/// std::invalid_argument); colour encodes the third coordinate.
PlotFiles write_scatter3d_plot(const Eigen::MatrixXd& points, const std::filesystem::path& dir,
                               const std::string& stem, const std::string& title,
                               const std::array<std::string, 3>& axis_labels);

/// Runs gnuplot on `plot.script` in the script's folder. Throws PlotError when gnuplot is not on
/// PATH, exits non-zero, or leaves no PNG.
void render_plot(const PlotFiles& plot);

}  // namespace datethin::learning
