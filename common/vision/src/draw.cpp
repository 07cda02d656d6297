#include "datethin/vision/draw.hpp"

#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace datethin::vision {
namespace {

void draw_outline(cv::Mat& image, const cv::Mat& mask, const cv::Scalar& colour) {
  if (mask.empty() || cv::countNonZero(mask) == 0) return;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(image, contours, -1, colour, 1, cv::LINE_8);
}

void draw_box(cv::Mat& image, const std::array<cv::Point2f, 4>& c, const cv::Scalar& colour,
              int thickness) {
  for (std::size_t i = 0; i < 4; ++i)
    cv::line(image, c[i], c[(i + 1) % 4], colour, thickness, cv::LINE_AA);
}

}  // namespace

cv::Mat draw_result(const cv::Mat& bgr, const PerceptionResult& result,
                    const PixelRectangle* reference) {
  cv::Mat out = bgr.clone();
  const int thick = std::max(1, out.cols / 640);
  draw_outline(out, result.segmentation.spikelets, cv::Scalar(255, 255, 0));
  draw_outline(out, result.segmentation.rachis, cv::Scalar(255, 0, 255));
  if (reference != nullptr) draw_box(out, reference->corners_image, cv::Scalar(0, 200, 0), thick);
  if (result.found) {
    draw_box(out, result.rectangle.corners_image, cv::Scalar(0, 0, 255), thick);
    const cv::Point bp(static_cast<int>(std::lround(result.bundling_point_px.x())),
                       static_cast<int>(std::lround(result.bundling_point_px.y())));
    cv::drawMarker(out, bp, cv::Scalar(255, 0, 0), cv::MARKER_CROSS, 10 * thick, 2 * thick,
                   cv::LINE_AA);
    char text[160];
    std::snprintf(text, sizeof text, "LS %.1f cm  WS %.1f cm  AS %.1f deg  FD %.1f cm  flags %u",
                  result.spikelet_length_cm, result.spikelet_width_cm, result.spikelet_angle_deg,
                  result.first_fruitlet_distance_cm, result.quality_flags);
    cv::putText(out, text, cv::Point(8 * thick, 20 * thick), cv::FONT_HERSHEY_SIMPLEX, 0.5 * thick,
                cv::Scalar(0, 0, 0), thick, cv::LINE_AA);
  }
  return out;
}

}  // namespace datethin::vision
