#pragma once
// Debug pictures: the frame with the spikelet mask outline, the rotated rectangle, the bundling
// point and the task parameters written on it.
#include <opencv2/core.hpp>

#include "datethin/vision/perception.hpp"

namespace datethin::vision {

/// A copy of `bgr` with the result drawn on it: mask outline (cyan), rachis outline (magenta),
/// rectangle (red), bundling point (blue cross), and optionally a reference rectangle (green).
[[nodiscard]] cv::Mat draw_result(const cv::Mat& bgr, const PerceptionResult& result,
                                  const PixelRectangle* reference = nullptr);

}  // namespace datethin::vision
