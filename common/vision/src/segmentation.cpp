// Colour segmentation of a date bunch. Each pixel is classified once by hue and saturation into
// strand, fruitlet, rachis or other; the bunch is the 8-connected component of bunch-coloured
// pixels (rachis included, so the rachis joins strands it separates) holding the most spikelet
// pixels.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "colour_classes.hpp"
#include "datethin/vision/perception.hpp"
#include "datethin/vision/row_scan.hpp"

namespace datethin::vision {
namespace {

using colour::Bands;
using colour::bands_of;
using colour::classify;
using colour::fruit;
using colour::Material;
using colour::other;
using colour::rachis;
using colour::strand;

// Whether a pixel of component `main` lies within `gap` (Chebyshev distance, the square
// structuring element) of a given pixel: a window sum of the main component's integral image over
// `area`, which must hold every main pixel. One sum per pixel asked about, where a dilation by the
// 81 px square of a 1280x960 frame cost more than the labelling.
class MainReach {
 public:
  MainReach(const cv::Mat& labels, int main, const cv::Rect& area, int gap)
      : area_(area), gap_(gap) {
    cv::integral(labels(area) == main, sum_, CV_32S);
  }
  /// (x, y) in `labels` coordinates, inside `area`.
  [[nodiscard]] bool reaches(int x, int y) const {
    const int x0 = std::max(x - area_.x - gap_, 0);
    const int x1 = std::min(x - area_.x + gap_ + 1, area_.width);
    const int y0 = std::max(y - area_.y - gap_, 0);
    const int y1 = std::min(y - area_.y + gap_ + 1, area_.height);
    return sum_.at<int>(y1, x1) - sum_.at<int>(y0, x1) - sum_.at<int>(y1, x0) +
               sum_.at<int>(y0, x0) >
           0;
  }

 private:
  cv::Rect area_;
  int gap_;
  cv::Mat sum_;
};

// Whether component `j` has a pixel inside `cand` that `main` reaches.
bool reaches(const cv::Mat& labels, const MainReach& main, int j, const cv::Rect& cand) {
  for (int y = cand.y; y < cand.y + cand.height; ++y) {
    const auto* l = labels.ptr<int>(y);
    for (int x = cand.x; x < cand.x + cand.width; ++x) {
      if (l[x] == j && main.reaches(x, y)) return true;
    }
  }
  return false;
}

struct Components {
  std::vector<cv::Rect> boxes;       ///< per label (0 the background: empty)
  std::vector<int> spikelet_pixels;  ///< per label: its strand and fruit pixels
};

// Bounding box and spikelet pixel count of each label of `labels` (n labels, 0 the background).
// Walks the rows run by run: a label's pixels in a row are mostly contiguous, so a box is updated
// once per run, not once per pixel.
Components component_boxes(const cv::Mat& labels, const cv::Mat& materials, int n) {
  struct Extent {
    int x_lo{std::numeric_limits<int>::max()};
    int y_lo{std::numeric_limits<int>::max()};
    int x_hi{-1};
    int y_hi{-1};
  };
  std::vector<Extent> extent(static_cast<std::size_t>(n));
  Components out{std::vector<cv::Rect>(static_cast<std::size_t>(n)),
                 std::vector<int>(static_cast<std::size_t>(n), 0)};
  for (int y = 0; y < labels.rows; ++y) {
    const auto* l = labels.ptr<int>(y);
    const auto* m = materials.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols;) {
      const int label = l[x];
      if (label == 0) {
        ++x;
        continue;
      }
      const int x0 = x;
      int spikelets = 0;
      for (; x < labels.cols && l[x] == label; ++x)
        spikelets += (m[x] == strand || m[x] == fruit) ? 1 : 0;
      Extent& e = extent[static_cast<std::size_t>(label)];
      e.x_lo = std::min(e.x_lo, x0);
      e.x_hi = std::max(e.x_hi, x - 1);
      e.y_lo = std::min(e.y_lo, y);
      e.y_hi = y;
      out.spikelet_pixels[static_cast<std::size_t>(label)] += spikelets;
    }
  }
  for (std::size_t j = 1; j < extent.size(); ++j) {
    const Extent& e = extent[j];
    if (e.x_hi >= 0)
      out.boxes[j] = cv::Rect(e.x_lo, e.y_lo, e.x_hi - e.x_lo + 1, e.y_hi - e.y_lo + 1);
  }
  return out;
}

// Parts of the same bunch can be cut off from it in the image (a fruit group whose strand runs
// behind other fruit, a strand hidden by the rachis): spikelet-coloured components within `gap`
// pixels of the main one `best` join it. Clutter rarely passes the colour test, so this costs
// little on cluttered frames. Returns per label whether it is kept.
std::vector<char> merge_near_components(const cv::Mat& labels, const Components& components,
                                        int best, int gap) {
  const auto n = static_cast<int>(components.boxes.size());
  const std::vector<int>& spikelet_count = components.spikelet_pixels;
  const auto box = [&components](int label) {
    return components.boxes[static_cast<std::size_t>(label)];
  };
  std::vector<char> keep(static_cast<std::size_t>(n), 0);
  keep[static_cast<std::size_t>(best)] = 1;
  const cv::Rect image_rect(0, 0, labels.cols, labels.rows);
  const cv::Rect main_box = box(best);
  const cv::Rect near = (main_box + cv::Size(2 * gap, 2 * gap) - cv::Point(gap, gap)) & image_rect;
  // Candidates: other spikelet components whose box meets the main box grown by the gap. Each is
  // searched in its own box (a fruit group is small); when the boxes together would exceed the
  // grown box, one pass over it tests them all.
  std::vector<int> candidates;
  long long candidate_area = 0;
  for (int j = 1; j < n; ++j) {
    if (j == best || spikelet_count[static_cast<std::size_t>(j)] == 0) continue;
    const cv::Rect cand = box(j) & near;
    if (cand.area() == 0) continue;
    candidates.push_back(j);
    candidate_area += cand.area();
  }
  if (candidates.empty()) return keep;
  const MainReach main_reach(labels, best, near, gap);
  if (candidate_area < near.area()) {
    for (const int j : candidates) {
      if (reaches(labels, main_reach, j, box(j) & near)) keep[static_cast<std::size_t>(j)] = 1;
    }
    return keep;
  }
  for (int y = near.y; y < near.y + near.height; ++y) {
    const auto* l = labels.ptr<int>(y);
    for (int x = near.x; x < near.x + near.width; ++x) {
      const auto j = static_cast<std::size_t>(l[x]);
      if (j > 0 && keep[j] == 0 && spikelet_count[j] > 0 && main_reach.reaches(x, y)) keep[j] = 1;
    }
  }
  return keep;
}

// The kept pixels over `bounds`: the main component over the bounds, then each other kept
// component in its own box, by OpenCV's vector compares (a per-pixel look-up of the label's
// verdict stalls on every load).
cv::Mat kept_pixels(const cv::Mat& labels, const Components& components,
                    const std::vector<char>& keep, int best, const cv::Rect& bounds) {
  cv::Mat kept = labels(bounds) == best;
  for (std::size_t j = 1; j < keep.size(); ++j) {
    if (static_cast<int>(j) == best || keep[j] == 0) continue;
    const cv::Rect in_bounds = components.boxes[j] - bounds.tl();
    cv::Mat part = kept(in_bounds);
    cv::bitwise_or(part, labels(components.boxes[j]) == static_cast<int>(j), part);
  }
  return kept;
}

// Splits the kept pixels by material into `out`'s masks over its bounds (`out.spikelets` and
// `out.rachis` are views of the region); outside the bounds both masks stay zero.
void split_by_material(const cv::Mat& materials, const cv::Mat& kept, bool has_rachis,
                       Segmentation& out) {
  const cv::Rect& k = out.bounds;
  if (has_rachis) {
    cv::Mat spikelets = out.spikelets(k);
    cv::Mat rachis_mask = out.rachis(k);
    cv::compare(materials(k), rachis, rachis_mask, cv::CMP_EQ);
    cv::bitwise_and(rachis_mask, kept, rachis_mask);
    cv::subtract(kept, rachis_mask, spikelets);  // both 0 or 255: kept and not rachis
    // Over the bounds only: a full-frame mask would cost its zeroing on every frame.
    cv::compare(materials(k), fruit, out.fruitlets, cv::CMP_EQ);
    cv::bitwise_and(out.fruitlets, kept, out.fruitlets);
    out.rachis_pixels = cv::countNonZero(rachis_mask);
    out.spikelet_pixels = cv::countNonZero(spikelets);
    out.fruitlet_pixels = cv::countNonZero(out.fruitlets);
  } else {
    kept.copyTo(out.spikelets(k));
    out.spikelet_pixels = cv::countNonZero(kept);
  }
}

// Works inside `roi`, the bounding box of every classified pixel: connected components over the
// whole frame would cost more than the classification itself.
Segmentation select_component(const cv::Mat& full_materials, const cv::Rect& roi, bool has_rachis,
                              double merge_gap_px) {
  Segmentation out;
  out.spikelets = cv::Mat::zeros(full_materials.size(), CV_8UC1);
  out.rachis = cv::Mat::zeros(full_materials.size(), CV_8UC1);
  if (roi.area() == 0) return out;
  cv::Mat full_spikelets = out.spikelets;
  cv::Mat full_rachis = out.rachis;
  out.spikelets = full_spikelets(roi);
  out.rachis = full_rachis(roi);
  const cv::Mat materials = full_materials(roi);
  const cv::Mat any = materials > 0;
  cv::Mat labels;
  // Labels only: OpenCV's statistics pass (areas, boxes and centroids in double) cost three times
  // the labelling; the boxes and spikelet counts come from one pass over the label runs instead.
  const int n = cv::connectedComponents(any, labels, 8, CV_32S);
  if (n <= 1) return out;
  const Components components = component_boxes(labels, materials, n);
  const std::vector<int>& spikelet_count = components.spikelet_pixels;
  const auto best = static_cast<int>(
      std::max_element(spikelet_count.begin() + 1, spikelet_count.end()) - spikelet_count.begin());
  if (spikelet_count[static_cast<std::size_t>(best)] == 0) {
    out.spikelets = full_spikelets;
    out.rachis = full_rachis;
    return out;
  }
  const int gap = std::max(1, static_cast<int>(std::lround(merge_gap_px)));
  const std::vector<char> keep = merge_near_components(labels, components, best, gap);
  out.bounds = components.boxes[static_cast<std::size_t>(best)];
  for (int j = 1; j < n; ++j) {
    const auto label = static_cast<std::size_t>(j);
    if (keep[label] != 0) out.bounds |= components.boxes[label];
  }
  split_by_material(materials, kept_pixels(labels, components, keep, best, out.bounds), has_rachis,
                    out);
  out.spikelets = full_spikelets;
  out.rachis = full_rachis;
  out.bounds += roi.tl();
  return out;
}

}  // namespace

namespace {

// Classifies the pixels of `rect` into `materials` (same size as `bgr`); returns the bounding box
// of the bunch-coloured ones (empty when none).
cv::Rect classify_region(const cv::Mat& bgr, const cv::Rect& rect, const Bands& b,
                         cv::Mat& materials) {
  int x_lo = rect.x + rect.width;
  int x_hi = -1;
  int y_lo = rect.y + rect.height;
  int y_hi = -1;
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    auto* m = materials.ptr<std::uint8_t>(y) + rect.x;
    colour::classify_row(bgr.ptr<std::uint8_t>(y) + 3 * rect.x, m, rect.width, b);
    const int row_lo = first_nonzero(m, 0, rect.width);  // `other` is 0
    if (row_lo < 0) continue;
    const int row_hi = last_nonzero(m, row_lo, rect.width);
    x_lo = std::min(x_lo, rect.x + row_lo);
    x_hi = std::max(x_hi, rect.x + row_hi);
    y_lo = std::min(y_lo, y);
    y_hi = y;
  }
  return x_hi < 0 ? cv::Rect() : cv::Rect(x_lo, y_lo, x_hi - x_lo + 1, y_hi - y_lo + 1);
}

// Sampling step of the coarse pass: about 240 samples along the shorter side; 1 (no coarse pass)
// for frames up to 479 px.
int coarse_step(const cv::Mat& bgr) {
  return std::max(1, std::min(bgr.cols, bgr.rows) / 240);
}

// Where to look at full resolution: the bunch found on every `step`-th pixel of every `step`-th
// row, grown by the merge gap and a margin for thin strands the samples missed. Empty when the
// coarse pass finds no spikelets (then the whole frame is classified).
cv::Rect coarse_region(const cv::Mat& bgr, int step, const Bands& b, double merge_gap_px) {
  const int cw = (bgr.cols + step - 1) / step;
  const int ch = (bgr.rows + step - 1) / step;
  cv::Mat coarse(ch, cw, CV_8UC1);
  int x_lo = cw;
  int x_hi = -1;
  int y_lo = ch;
  int y_hi = -1;
  for (int cy = 0; cy < ch; ++cy) {
    const auto* row = bgr.ptr<std::uint8_t>(cy * step);
    auto* m = coarse.ptr<std::uint8_t>(cy);
    for (int cx = 0; cx < cw; ++cx) {
      const auto* p = row + 3 * cx * step;
      const Material c = classify(p[0], p[1], p[2], b);
      m[cx] = c;
      if (c != other) {
        x_lo = std::min(x_lo, cx);
        x_hi = std::max(x_hi, cx);
        y_lo = std::min(y_lo, cy);
        y_hi = std::max(y_hi, cy);
      }
    }
  }
  if (x_hi < 0) return {};
  const Segmentation seg = select_component(
      coarse, cv::Rect(x_lo, y_lo, x_hi - x_lo + 1, y_hi - y_lo + 1), true, merge_gap_px / step);
  if (seg.spikelet_pixels == 0) return {};
  const cv::Rect box(seg.bounds.x * step, seg.bounds.y * step, seg.bounds.width * step,
                     seg.bounds.height * step);
  const int margin = static_cast<int>(std::ceil(merge_gap_px)) + 4 * step;
  return (box + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) &
         cv::Rect(0, 0, bgr.cols, bgr.rows);
}

// The selection found inside `region` is the whole frame's when the kept components, grown by the
// merge gap, stay off the region's edges (other than the frame's own border).
bool inside_region(const Segmentation& seg, const cv::Rect& region, const cv::Size& frame,
                   double merge_gap_px) {
  const int gap = static_cast<int>(std::ceil(merge_gap_px)) + 1;
  const cv::Rect& k = seg.bounds;
  const bool left = region.x == 0 || k.x - gap > region.x;
  const bool top = region.y == 0 || k.y - gap > region.y;
  const bool right =
      region.x + region.width == frame.width || k.x + k.width + gap < region.x + region.width;
  const bool bottom =
      region.y + region.height == frame.height || k.y + k.height + gap < region.y + region.height;
  return left && top && right && bottom;
}

}  // namespace

Segmentation segment_spikelets(const cv::Mat& bgr, bool grey, const SegmentationParams& params) {
  CV_Assert(bgr.type() == CV_8UC3);
  const double merge_gap = params.merge_gap_fraction * std::hypot(bgr.cols, bgr.rows);
  if (grey) {
    // No colour: Otsu separates the darker bunch from the brighter sky; strands, fruit and rachis
    // are one class, so the rachis stays in the mask (LS too long by the exposed rachis).
    cv::Mat materials(bgr.size(), CV_8UC1);
    cv::Mat g;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    cv::threshold(
        g, materials, 0, fruit,
        (params.mono_dark_object ? cv::THRESH_BINARY_INV : cv::THRESH_BINARY) | cv::THRESH_OTSU);
    return select_component(materials, cv::Rect(0, 0, bgr.cols, bgr.rows), false, merge_gap);
  }
  const Bands b = bands_of(params.colour);
  const cv::Rect frame(0, 0, bgr.cols, bgr.rows);
  // Large frames: find the bunch on a sparse grid first, then classify at full resolution only
  // around it. The result is the full-frame one whenever the bunch found lies inside that region
  // with the merge gap to spare (checked; otherwise the whole frame is classified).
  const int step = coarse_step(bgr);
  const cv::Rect region = step > 1 ? coarse_region(bgr, step, b, merge_gap) : cv::Rect();
  if (region.area() > 0 && region != frame) {
    cv::Mat materials(bgr.size(), CV_8UC1);  // only `region` is written and read
    const cv::Rect classified = classify_region(bgr, region, b, materials);
    Segmentation seg = select_component(materials, classified, true, merge_gap);
    if (seg.spikelet_pixels > 0 && inside_region(seg, region, bgr.size(), merge_gap)) return seg;
  }
  cv::Mat materials(bgr.size(), CV_8UC1);
  const cv::Rect classified = classify_region(bgr, frame, b, materials);
  return select_component(materials, classified, true, merge_gap);
}

}  // namespace datethin::vision
