// segment_spikelets against a plain reference of the same definition: every pixel classified by
// hue and saturation one at a time, connected components over the whole frame with OpenCV's own
// statistics, and fragments merged by dilating the main component with the gap square. The library
// takes shortcuts (a coarse pass, vector classification, boxes from label runs, an integral image
// for the gap): on rendered bunches, on fragments placed around a blob and on noise, its masks,
// counts and bounds must be exactly the reference's.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/vision/perception.hpp"

namespace db = datethin::bunch;
namespace dv = datethin::vision;

namespace {

enum : std::uint8_t { class_other = 0, class_strand = 1, class_fruit = 2, class_rachis = 3 };

// DESIGN 4.3's colour test: value and saturation from the brightest and darkest channel, hue in
// degrees in single precision; hues above 300 degrees and blue-brightest pixels are in no band.
std::uint8_t reference_material(int b, int g, int r, const dv::ColourModel& c) {
  const int mx = std::max({b, g, r});
  const bool red_max = r >= g && r >= b;
  if (red_max && g < b) return class_other;
  if (!red_max && g < b) return class_other;
  const int mn = red_max ? b : std::min(r, b);
  const auto v = static_cast<float>(mx);
  const auto d = static_cast<float>(mx - mn);
  const float any_s = static_cast<float>(
      std::min({c.strand_saturation_min, c.fruit_saturation_min, c.rachis_saturation_min}));
  if (v < static_cast<float>(c.value_min) || d < any_s * v) return class_other;
  const float h = red_max ? 60.0F * static_cast<float>(g - b) / d
                          : 60.0F * (2.0F + static_cast<float>(b - r) / d);
  const float s = d / v;
  const auto in = [&](double lo, double hi, double s_min, bool hi_open) {
    const bool below_hi = hi_open ? h < static_cast<float>(hi) : h <= static_cast<float>(hi);
    return h >= static_cast<float>(lo) && below_hi && s >= static_cast<float>(s_min);
  };
  if (in(c.strand_hue_min_deg, c.strand_hue_max_deg, c.strand_saturation_min, false))
    return class_strand;
  if (in(c.fruit_hue_min_deg, c.fruit_hue_max_deg, c.fruit_saturation_min, false))
    return class_fruit;
  if (in(c.rachis_hue_min_deg, c.rachis_hue_max_deg, c.rachis_saturation_min, true))
    return class_rachis;
  return class_other;
}

dv::Segmentation reference_segmentation(const cv::Mat& bgr, const dv::SegmentationParams& params) {
  cv::Mat materials(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      materials.at<std::uint8_t>(y, x) = reference_material(p[0], p[1], p[2], params.colour);
    }
  }
  dv::Segmentation out;
  out.spikelets = cv::Mat::zeros(bgr.size(), CV_8UC1);
  out.rachis = cv::Mat::zeros(bgr.size(), CV_8UC1);
  out.fruitlets = cv::Mat::zeros(bgr.size(), CV_8UC1);
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int n =
      cv::connectedComponentsWithStats(materials > 0, labels, stats, centroids, 8, CV_32S);
  std::vector<int> spikelets(static_cast<std::size_t>(n), 0);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const std::uint8_t m = materials.at<std::uint8_t>(y, x);
      if (m == class_strand || m == class_fruit)
        ++spikelets[static_cast<std::size_t>(labels.at<int>(y, x))];
    }
  }
  if (n <= 1) return out;
  const auto best = static_cast<int>(std::max_element(spikelets.begin() + 1, spikelets.end()) -
                                     spikelets.begin());
  if (spikelets[static_cast<std::size_t>(best)] == 0) return out;
  const int gap = std::max(
      1, static_cast<int>(std::lround(params.merge_gap_fraction * std::hypot(bgr.cols, bgr.rows))));
  cv::Mat reach;
  cv::dilate(labels == best, reach,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * gap + 1, 2 * gap + 1)));
  std::vector<char> keep(static_cast<std::size_t>(n), 0);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const auto j = static_cast<std::size_t>(labels.at<int>(y, x));
      if (j > 0 && spikelets[j] > 0 && reach.at<std::uint8_t>(y, x) != 0) keep[j] = 1;
    }
  }
  bool first = true;
  for (int j = 1; j < n; ++j) {
    if (keep[static_cast<std::size_t>(j)] == 0) continue;
    const cv::Rect box(stats.at<int>(j, cv::CC_STAT_LEFT), stats.at<int>(j, cv::CC_STAT_TOP),
                       stats.at<int>(j, cv::CC_STAT_WIDTH), stats.at<int>(j, cv::CC_STAT_HEIGHT));
    out.bounds = first ? box : (out.bounds | box);
    first = false;
  }
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      if (keep[static_cast<std::size_t>(labels.at<int>(y, x))] == 0) continue;
      if (materials.at<std::uint8_t>(y, x) == class_rachis) {
        out.rachis.at<std::uint8_t>(y, x) = 255;
        ++out.rachis_pixels;
      } else {
        out.spikelets.at<std::uint8_t>(y, x) = 255;
        ++out.spikelet_pixels;
        if (materials.at<std::uint8_t>(y, x) == class_fruit) {
          out.fruitlets.at<std::uint8_t>(y, x) = 255;
          ++out.fruitlet_pixels;
        }
      }
    }
  }
  return out;
}

void expect_same(const dv::Segmentation& got, const dv::Segmentation& want,
                 const std::string& what) {
  EXPECT_EQ(got.spikelet_pixels, want.spikelet_pixels) << what;
  EXPECT_EQ(got.rachis_pixels, want.rachis_pixels) << what;
  EXPECT_EQ(got.bounds, want.bounds) << what;
  ASSERT_EQ(got.spikelets.size(), want.spikelets.size()) << what;
  EXPECT_EQ(cv::countNonZero(got.spikelets != want.spikelets), 0)
      << what << ": spikelet masks differ";
  EXPECT_EQ(cv::countNonZero(got.rachis != want.rachis), 0) << what << ": rachis masks differ";
  EXPECT_EQ(got.fruitlet_pixels, want.fruitlet_pixels) << what;
  if (want.fruitlet_pixels > 0) {
    ASSERT_EQ(got.fruitlets.size(), want.bounds.size())
        << what << ": the fruitlet mask covers the bounds";
    EXPECT_EQ(cv::countNonZero(got.fruitlets != want.fruitlets(want.bounds)), 0)
        << what << ": fruitlet masks differ";
  }
}

// BGR colours inside each band of the default colour model (hue 38, 70 and 34 degrees).
const cv::Scalar kStrandBgr(40, 141, 200);
const cv::Scalar kFruitBgr(50, 200, 175);
const cv::Scalar kRachisBgr(50, 135, 200);

}  // namespace

TEST(Segmentation, RenderedBunchesMatchTheReferenceAtBothSizes) {
  for (const auto& set : db::table2_all()) {
    for (const bool clutter : {false, true}) {
      for (const cv::Size size : {cv::Size(1280, 960), cv::Size(640, 480)}) {
        const db::PinholeCamera camera = db::PinholeCamera{}.resized(size.width, size.height);
        const std::uint64_t seed =
            31 + 7 * static_cast<std::uint64_t>(set.whorl) + static_cast<std::uint64_t>(set.epoch);
        const db::Bunch bunch = db::generate_bunch(set.whorl, set.epoch, seed);
        const cv::Mat bgr = db::render_bunch(bunch, db::default_bunch_pose(bunch, camera), camera,
                                             {.clutter = clutter, .clutter_seed = seed});
        const dv::SegmentationParams params;
        expect_same(dv::segment_spikelets(bgr, false, params), reference_segmentation(bgr, params),
                    "whorl " + std::to_string(static_cast<int>(set.whorl)) + " epoch " +
                        std::to_string(static_cast<int>(set.epoch)) +
                        (clutter ? " cluttered " : " clean ") + std::to_string(size.width) + "x" +
                        std::to_string(size.height));
      }
    }
  }
}

TEST(Segmentation, FragmentsJoinWithinTheGapAndOnlyThere) {
  // A strand-coloured blob with fruit fragments scattered around it at every distance, some just
  // inside the merge gap and some just outside, and a rachis band above it; odd widths exercise
  // the scalar tail of the vector classification.
  for (const cv::Size size : {cv::Size(1283, 961), cv::Size(641, 479)}) {
    cv::RNG rng(20261221);
    cv::Mat bgr(size, CV_8UC3, cv::Scalar(230, 180, 120));  // sky: blue brightest
    const cv::Point centre(size.width / 2, size.height / 2);
    cv::ellipse(bgr, centre, cv::Size(size.width / 10, size.height / 6), 15.0, 0.0, 360.0,
                kStrandBgr, cv::FILLED);
    cv::rectangle(bgr, cv::Rect(centre.x - 4, centre.y - size.height / 3, 9, size.height / 6),
                  kRachisBgr, cv::FILLED);
    for (int i = 0; i < 400; ++i) {
      const cv::Point p(rng.uniform(0, size.width), rng.uniform(0, size.height));
      cv::circle(bgr, p, rng.uniform(0, 4), i % 5 == 0 ? kRachisBgr : kFruitBgr, cv::FILLED);
    }
    const dv::SegmentationParams params;
    const dv::Segmentation got = dv::segment_spikelets(bgr, false, params);
    const dv::Segmentation want = reference_segmentation(bgr, params);
    expect_same(got, want,
                "fragments " + std::to_string(size.width) + "x" + std::to_string(size.height));
    // Not trivially so: some fragments joined the blob and some did not.
    const int blob =
        cv::countNonZero(dv::segment_spikelets(
                             [&] {
                               cv::Mat only(size, CV_8UC3, cv::Scalar(230, 180, 120));
                               cv::ellipse(only, centre, cv::Size(size.width / 10, size.height / 6),
                                           15.0, 0.0, 360.0, kStrandBgr, cv::FILLED);
                               return only;
                             }(),
                             false, params)
                             .spikelets);
    EXPECT_GT(got.spikelet_pixels, blob);
    cv::Mat fruit_anywhere;
    cv::inRange(bgr, kFruitBgr, kFruitBgr, fruit_anywhere);
    EXPECT_LT(got.spikelet_pixels, blob + cv::countNonZero(fruit_anywhere));
  }
}

TEST(Segmentation, NoiseMatchesTheReference) {
  // Uniform noise: every colour, so every branch of the colour test and thousands of components.
  for (const cv::Size size : {cv::Size(1280, 960), cv::Size(333, 250)}) {
    cv::Mat bgr(size, CV_8UC3);
    cv::RNG rng(7);
    rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
    const dv::SegmentationParams params;
    expect_same(dv::segment_spikelets(bgr, false, params), reference_segmentation(bgr, params),
                "noise " + std::to_string(size.width) + "x" + std::to_string(size.height));
  }
}

TEST(ColourKernel, IsTheOneTheEnvironmentAndTheCpuAllow) {
  // The tests run twice (CMakeLists.txt): as the CPU allows, and with DATETHIN_CPU_DISABLE=AVX2,
  // where the references above must hold for the 128-bit kernel too.
  const std::string name = dv::colour_kernel_name();
  const char* disabled = std::getenv("DATETHIN_CPU_DISABLE");
#if defined(__x86_64__)
  if (disabled != nullptr && std::string(disabled).find("AVX2") != std::string::npos) {
    EXPECT_EQ(name, "sse2");
  } else {
    EXPECT_EQ(name, __builtin_cpu_supports("avx2") ? "avx2" : "sse2");
  }
#else
  (void)disabled;
  EXPECT_FALSE(name.empty());
#endif
}
