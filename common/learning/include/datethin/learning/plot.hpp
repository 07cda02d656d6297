#pragma once
// PNG plots of the complexity analysis (thesis figures 11-13 and 15), drawn with OpenCV: axes,
// ticks, labels and legends included. Written with cv::imwrite; throws std::runtime_error on failure.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>

#include "datethin/learning/complexity.hpp"

namespace datethin::learning {

/// Figure 11 / 15A: explained variance per component (bars) and cumulative variance (line), with the
/// 95 % level marked.
void write_variance_plot(const PcaResult& pca, const std::filesystem::path& png, const std::string& title = "PCA explained variance");

/// Figure 12 / 15B: weight of each parameter in each of the first `components` components
/// (grouped bars; 0 = all).
void write_loadings_plot(const PcaResult& pca, const std::filesystem::path& png, int components = 0,
                         const std::string& title = "PCA loadings");

/// Figures 13 / 15C-D: 3-D scatter (first three columns of `points`) in an oblique projection with a
/// box, ticks and axis labels; colour encodes the third coordinate.
void write_scatter3d_plot(const Eigen::MatrixXd& points, const std::filesystem::path& png, const std::string& title,
                          const std::array<std::string, 3>& axis_labels);

}  // namespace datethin::learning
