// Perception against the exact reference (DESIGN 4.3), all nine whorl x epoch combinations, clean
// and cluttered: the rectangle measured on the rendered image against the minimum-area rectangle of
// the projected 3-D silhouette (spikelet tubes and fruitlet spheres, silhouette_outline_points +
// cv::minAreaRect), both converted to cm at the same depth. Fails when the median relative error of
// LS or WS exceeds 2 % or the median AS error exceeds 1 degree.
#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/vision/perception.hpp"

namespace db = datethin::bunch;
namespace dv = datethin::vision;

namespace {

constexpr int kBunches = 16;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Combination {
  db::Whorl whorl;
  db::Epoch epoch;
  bool clutter;
};

// Readable parameter in test output instead of gtest's byte dump.
[[maybe_unused]] void PrintTo(const Combination& c, std::ostream* os) {
  *os << "whorl " << static_cast<int>(c.whorl) << ", epoch " << static_cast<int>(c.epoch)
      << (c.clutter ? ", cluttered" : ", clean");
}

std::string name_of(const ::testing::TestParamInfo<Combination>& info) {
  return "Whorl" + std::to_string(static_cast<int>(info.param.whorl)) + "Epoch" +
         std::to_string(static_cast<int>(info.param.epoch)) + (info.param.clutter ? "Cluttered" : "Clean");
}

std::vector<Combination> all_combinations() {
  std::vector<Combination> out;
  for (const auto& set : db::table2_all()) {
    for (const bool clutter : {false, true}) out.push_back({set.whorl, set.epoch, clutter});
  }
  return out;
}

class VisionAccuracy : public ::testing::TestWithParam<Combination> {};

}  // namespace

TEST_P(VisionAccuracy, RectangleMatchesTheExactSilhouette) {
  const Combination c = GetParam();
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(640, 480);
  const dv::CameraIntrinsics k{camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, {}};
  db::BunchRenderer renderer;
  cv::Mat image;
  std::vector<double> ls, ws, as, bp_px;
  int found = 0;
  for (int i = 0; i < kBunches; ++i) {
    const std::uint64_t seed = 104729ULL * static_cast<std::uint64_t>(i + 1) + static_cast<std::uint64_t>(c.epoch);
    const db::Bunch bunch = db::generate_bunch(c.whorl, c.epoch, seed);
    const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
    renderer.render(bunch, pose, camera, {.clutter = c.clutter, .clutter_seed = seed ^ 0x5EEDULL}, image);
    const Eigen::Vector3d bp = db::bundling_point_base_m(bunch, pose);
    dv::PerceptionInput in;
    in.bgr = image;
    in.intrinsics = k;
    in.base_T_camera = camera.base_T_camera;
    in.range = dv::RangeMeasurement{.range_m = (bp - camera.base_T_camera.translation()).norm(),
                                    .sensor_position_base_m = camera.base_T_camera.translation()};
    const dv::PerceptionResult r = dv::perceive(in);
    if (!r.found) continue;
    ++found;
    const dv::PixelRectangle ref =
        dv::measure_rectangle(db::silhouette_outline_points(db::silhouette(bunch, pose), camera), k, 0.0);
    const double ref_ls = dv::pixels_to_cm(ref.long_side_px, r.bundling_depth_m, k);
    const double ref_ws = dv::pixels_to_cm(ref.short_side_px, r.bundling_depth_m, k);
    ls.push_back(std::abs(r.spikelet_length_cm - ref_ls) / ref_ls);
    ws.push_back(std::abs(r.spikelet_width_cm - ref_ws) / ref_ws);
    as.push_back(std::abs(dv::angle_difference_deg(r.spikelet_angle_deg, ref.angle_deg)));
    bp_px.push_back((r.bundling_point_px - *camera.project(bp)).norm());
    EXPECT_EQ(r.quality_flags, dv::quality::ok) << "seed " << seed;
  }
  ASSERT_EQ(found, kBunches);
  EXPECT_LE(median(ls), 0.02);
  EXPECT_LE(median(ws), 0.02);
  EXPECT_LE(median(as), 1.0);
  // The bundling point: within 1.5 px on broom-shaped (1st epoch) bunches; arched bunches hide
  // the ring behind strands that hug the rachis, so the estimate sits higher (docs/vision.md).
  EXPECT_LE(median(bp_px), c.epoch == db::Epoch::first ? 1.5 : 35.0);
  RecordProperty("median_ls_error", std::to_string(median(ls)));
  RecordProperty("median_ws_error", std::to_string(median(ws)));
  RecordProperty("median_as_error_deg", std::to_string(median(as)));
}

INSTANTIATE_TEST_SUITE_P(AllNine, VisionAccuracy, ::testing::ValuesIn(all_combinations()), name_of);

// Grey frames have no colour to separate strands, fruit and rachis: the bunch is still found and
// its rectangle covers the spikelets (it also covers the exposed rachis, so LS may be longer).
TEST(VisionGrey, Mono8FrameFindsTheBunch) {
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(640, 480);
  const dv::CameraIntrinsics k{camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, {}};
  const db::Bunch bunch = db::generate_bunch(db::Whorl::first, db::Epoch::first, 77);
  const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
  cv::Mat grey;
  cv::cvtColor(db::render_bunch(bunch, pose, camera), grey, cv::COLOR_BGR2GRAY);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  dv::PerceptionInput in;
  in.bgr = bgr;
  in.grey = true;
  in.intrinsics = k;
  in.base_T_camera = camera.base_T_camera;
  const dv::PerceptionResult r = dv::perceive(in);
  ASSERT_TRUE(r.found);
  const dv::PixelRectangle ref =
      dv::measure_rectangle(db::silhouette_outline_points(db::silhouette(bunch, pose), camera), k, 0.0);
  EXPECT_GE(r.rectangle.long_side_px, 0.97 * ref.long_side_px);
  EXPECT_NEAR(r.rectangle.short_side_px, ref.short_side_px, 0.1 * ref.short_side_px);
  EXPECT_TRUE(r.quality_flags & dv::quality::no_sonar);
}
