// Colour segmentation of a date bunch. Each pixel is classified once by hue and saturation into
// strand, fruitlet, rachis or other; the bunch is the 8-connected component of bunch-coloured pixels
// (rachis included, so the rachis joins strands it separates) holding the most spikelet pixels.
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "datethin/vision/perception.hpp"

namespace datethin::vision {
namespace {

enum Material : std::uint8_t { other = 0, strand = 1, fruit = 2, rachis = 3 };

struct Bands {
  float strand_lo, strand_hi, strand_s;
  float fruit_lo, fruit_hi, fruit_s;
  float rachis_lo, rachis_hi, rachis_s;
  float value_min;
  float any_s;  // the lowest saturation of any band: cheap early rejection of sky and haze
};

Bands bands_of(const ColourModel& c) {
  Bands b{};
  b.strand_lo = static_cast<float>(c.strand_hue_min_deg);
  b.strand_hi = static_cast<float>(c.strand_hue_max_deg);
  b.strand_s = static_cast<float>(c.strand_saturation_min);
  b.fruit_lo = static_cast<float>(c.fruit_hue_min_deg);
  b.fruit_hi = static_cast<float>(c.fruit_hue_max_deg);
  b.fruit_s = static_cast<float>(c.fruit_saturation_min);
  b.rachis_lo = static_cast<float>(c.rachis_hue_min_deg);
  b.rachis_hi = static_cast<float>(c.rachis_hue_max_deg);
  b.rachis_s = static_cast<float>(c.rachis_saturation_min);
  b.value_min = static_cast<float>(c.value_min);
  b.any_s = std::min({b.strand_s, b.fruit_s, b.rachis_s});
  return b;
}

// Hue in degrees computed in float from the 8-bit channels: OpenCV's 8-bit HSV quantises hue to
// 2 degrees, too coarse for the 4 degrees between strand and rachis. The brightest channel is found
// first so sky (blue brightest) leaves after two comparisons; the float arithmetic is the same for
// every pixel that reaches it.
[[gnu::always_inline]] inline Material classify(int bl, int gr, int rd, const Bands& b) {
  int mx;
  int mn;
  bool red_max;
  if (rd >= gr && rd >= bl) {
    if (gr < bl) return other;  // hue above 300 degrees: in no band
    mx = rd;
    mn = bl;
    red_max = true;
  } else if (gr >= bl) {
    mx = gr;
    mn = std::min(rd, bl);
    red_max = false;
  } else {
    return other;  // blue is brightest: sky
  }
  const auto v = static_cast<float>(mx);
  if (v < b.value_min) return other;
  const auto d = static_cast<float>(mx - mn);
  if (d < b.any_s * v) return other;
  const float h = red_max ? 60.0F * static_cast<float>(gr - bl) / d
                          : 60.0F * (2.0F + static_cast<float>(bl - rd) / d);
  const float s = d / v;
  if (h >= b.strand_lo && h <= b.strand_hi && s >= b.strand_s) return strand;
  if (h >= b.fruit_lo && h <= b.fruit_hi && s >= b.fruit_s) return fruit;
  if (h >= b.rachis_lo && h < b.rachis_hi && s >= b.rachis_s) return rachis;
  return other;
}

// Whether component `j` (its pixels inside `cand`) has a pixel within `gap` (Chebyshev distance,
// the square structuring element) of a pixel of component `main`: the main component dilated over
// `cand` grown by the gap, which holds every main pixel that can reach it.
bool reaches(const cv::Mat& labels, int main, int j, const cv::Rect& cand, int gap) {
  const cv::Rect all(0, 0, labels.cols, labels.rows);
  const cv::Rect src = (cand + cv::Size(2 * gap, 2 * gap) - cv::Point(gap, gap)) & all;
  const cv::Mat main_mask = labels(src) == main;
  cv::Mat reach;
  cv::dilate(main_mask, reach, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * gap + 1, 2 * gap + 1)));
  const cv::Point o = cand.tl() - src.tl();
  for (int y = 0; y < cand.height; ++y) {
    const auto* l = labels.ptr<int>(cand.y + y) + cand.x;
    const auto* r = reach.ptr<std::uint8_t>(o.y + y) + o.x;
    for (int x = 0; x < cand.width; ++x) {
      if (l[x] == j && r[x] != 0) return true;
    }
  }
  return false;
}

// Works inside `roi`, the bounding box of every classified pixel: connected components over the
// whole frame would cost more than the classification itself.
Segmentation select_component(const cv::Mat& full_materials, const cv::Rect& roi, bool has_rachis, double merge_gap_px) {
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
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(any, labels, stats, centroids, 8, CV_32S);
  if (n <= 1) return out;
  std::vector<int> spikelet_count(static_cast<std::size_t>(n), 0);
  for (int y = 0; y < materials.rows; ++y) {
    const auto* m = materials.ptr<std::uint8_t>(y);
    const auto* l = labels.ptr<int>(y);
    for (int x = 0; x < materials.cols; ++x) {
      if (m[x] == strand || m[x] == fruit) ++spikelet_count[static_cast<std::size_t>(l[x])];
    }
  }
  const auto best = static_cast<int>(std::max_element(spikelet_count.begin() + 1, spikelet_count.end()) -
                                     spikelet_count.begin());
  if (spikelet_count[static_cast<std::size_t>(best)] == 0) {
    out.spikelets = full_spikelets;
    out.rachis = full_rachis;
    return out;
  }
  const auto box = [&](int label) {
    return cv::Rect(stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
                    stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT));
  };
  // Parts of the same bunch can be cut off from it in the image (a fruit group whose strand runs
  // behind other fruit, a strand hidden by the rachis): spikelet-coloured components within
  // `merge_gap_px` of the main one join it. Clutter rarely passes the colour test, so this costs
  // little on cluttered frames.
  std::vector<char> keep(static_cast<std::size_t>(n), 0);
  keep[static_cast<std::size_t>(best)] = 1;
  const int gap = std::max(1, static_cast<int>(std::lround(merge_gap_px)));
  const cv::Rect image_rect(0, 0, materials.cols, materials.rows);
  const cv::Rect main_box = box(best);
  const cv::Rect near = (main_box + cv::Size(2 * gap, 2 * gap) - cv::Point(gap, gap)) & image_rect;
  // Candidates: other spikelet components whose box meets the main box grown by the gap. Each is
  // tested on its own small window (a fruit group is small); when the windows together would
  // exceed the grown box, one dilation of the main component over it tests them all.
  std::vector<int> candidates;
  long long window_area = 0;
  for (int j = 1; j < n; ++j) {
    if (j == best || spikelet_count[static_cast<std::size_t>(j)] == 0) continue;
    const cv::Rect cand = box(j) & near;
    if (cand.area() == 0) continue;
    candidates.push_back(j);
    window_area += static_cast<long long>(cand.width + 2 * gap) * (cand.height + 2 * gap);
  }
  out.bounds = main_box;
  if (!candidates.empty() && window_area < near.area()) {
    for (const int j : candidates) {
      if (reaches(labels, best, j, box(j) & near, gap)) keep[static_cast<std::size_t>(j)] = 1;
    }
  } else if (!candidates.empty()) {
    cv::Mat main_mask = labels(near) == best;
    cv::Mat reach;
    cv::dilate(main_mask, reach, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * gap + 1, 2 * gap + 1)));
    for (int y = 0; y < near.height; ++y) {
      const auto* l = labels.ptr<int>(near.y + y) + near.x;
      const auto* r = reach.ptr<std::uint8_t>(y);
      for (int x = 0; x < near.width; ++x) {
        const int j = l[x];
        if (j > 0 && r[x] != 0 && spikelet_count[static_cast<std::size_t>(j)] > 0) keep[static_cast<std::size_t>(j)] = 1;
      }
    }
  }
  for (int j = 1; j < n; ++j) {
    if (keep[static_cast<std::size_t>(j)] != 0) out.bounds |= box(j);
  }
  for (int y = out.bounds.y; y < out.bounds.y + out.bounds.height; ++y) {
    const auto* m = materials.ptr<std::uint8_t>(y);
    const auto* l = labels.ptr<int>(y);
    auto* s = out.spikelets.ptr<std::uint8_t>(y);
    auto* r = out.rachis.ptr<std::uint8_t>(y);
    for (int x = out.bounds.x; x < out.bounds.x + out.bounds.width; ++x) {
      if (keep[static_cast<std::size_t>(l[x])] == 0 || l[x] == 0) continue;
      if (m[x] == rachis && has_rachis) {
        r[x] = 255;
        ++out.rachis_pixels;
      } else {
        s[x] = 255;
        ++out.spikelet_pixels;
      }
    }
  }
  out.spikelets = full_spikelets;
  out.rachis = full_rachis;
  out.bounds += roi.tl();
  return out;
}

}  // namespace

namespace {

// Classifies the pixels of `rect` into `materials` (same size as `bgr`); returns the bounding box
// of the bunch-coloured ones (empty when none).
cv::Rect classify_region(const cv::Mat& bgr, const cv::Rect& rect, const Bands& b, cv::Mat& materials) {
  int x_lo = rect.x + rect.width;
  int x_hi = -1;
  int y_lo = rect.y + rect.height;
  int y_hi = -1;
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    const auto* p = bgr.ptr<std::uint8_t>(y) + 3 * rect.x;
    auto* m = materials.ptr<std::uint8_t>(y);
    int row_lo = rect.x + rect.width;
    int row_hi = -1;
    for (int x = rect.x; x < rect.x + rect.width; ++x, p += 3) {
      const Material c = classify(p[0], p[1], p[2], b);
      m[x] = c;
      if (c != other) {
        row_lo = std::min(row_lo, x);
        row_hi = x;
      }
    }
    if (row_hi >= 0) {
      x_lo = std::min(x_lo, row_lo);
      x_hi = std::max(x_hi, row_hi);
      y_lo = std::min(y_lo, y);
      y_hi = y;
    }
  }
  return x_hi < 0 ? cv::Rect() : cv::Rect(x_lo, y_lo, x_hi - x_lo + 1, y_hi - y_lo + 1);
}

// Sampling step of the coarse pass: about 240 samples along the shorter side; 1 (no coarse pass)
// for frames up to 479 px.
int coarse_step(const cv::Mat& bgr) { return std::max(1, std::min(bgr.cols, bgr.rows) / 240); }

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
  const Segmentation seg = select_component(coarse, cv::Rect(x_lo, y_lo, x_hi - x_lo + 1, y_hi - y_lo + 1), true,
                                            merge_gap_px / step);
  if (seg.spikelet_pixels == 0) return {};
  const cv::Rect box(seg.bounds.x * step, seg.bounds.y * step, seg.bounds.width * step, seg.bounds.height * step);
  const int margin = static_cast<int>(std::ceil(merge_gap_px)) + 4 * step;
  return (box + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) & cv::Rect(0, 0, bgr.cols, bgr.rows);
}

// The selection found inside `region` is the whole frame's when the kept components, grown by the
// merge gap, stay off the region's edges (other than the frame's own border).
bool inside_region(const Segmentation& seg, const cv::Rect& region, const cv::Size& frame, double merge_gap_px) {
  const int gap = static_cast<int>(std::ceil(merge_gap_px)) + 1;
  const cv::Rect& k = seg.bounds;
  const bool left = region.x == 0 || k.x - gap > region.x;
  const bool top = region.y == 0 || k.y - gap > region.y;
  const bool right = region.x + region.width == frame.width || k.x + k.width + gap < region.x + region.width;
  const bool bottom = region.y + region.height == frame.height || k.y + k.height + gap < region.y + region.height;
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
    cv::threshold(g, materials, 0, fruit, (params.mono_dark_object ? cv::THRESH_BINARY_INV : cv::THRESH_BINARY) | cv::THRESH_OTSU);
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
