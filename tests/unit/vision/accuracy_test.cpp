// Perception against the exact reference (DESIGN 4.3), all nine whorl x epoch combinations, clean
// and cluttered, 10 bunches each: the reference axis runs from the true bundling point to the
// centroid of the projected 3-D silhouette (spikelet tubes and fruitlet spheres), LS and WS are
// that silhouette's extents along and across it, FD the axial distance to the bottom cluster's
// first fruitlets. Bounds are loose enough not to flake on 10 bunches; the goals' percentiles are
// measured over 150 bunches per cell by bench/vision/vision_bench.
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

constexpr int kBunches = 10;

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
         std::to_string(static_cast<int>(info.param.epoch)) +
         (info.param.clutter ? "Cluttered" : "Clean");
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

TEST_P(VisionAccuracy, TaskParametersMatchTheExactReference) {
  const Combination c = GetParam();
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(640, 480);
  const dv::CameraIntrinsics k{camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, {}};
  db::BunchRenderer renderer;
  cv::Mat image;
  std::vector<double> ls, ws, as, bp_cm, fd_cm;
  int found = 0;
  for (int i = 0; i < kBunches; ++i) {
    const std::uint64_t seed =
        104729ULL * static_cast<std::uint64_t>(i + 1) + static_cast<std::uint64_t>(c.epoch);
    const db::Bunch bunch = db::generate_bunch(c.whorl, c.epoch, seed);
    const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
    renderer.render(bunch, pose, camera, {.clutter = c.clutter, .clutter_seed = seed ^ 0x5EEDULL},
                    image);
    const Eigen::Vector3d bp = db::bundling_point_base_m(bunch, pose);
    dv::PerceptionInput in;
    in.bgr = image;
    in.intrinsics = k;
    in.base_T_camera = camera.base_T_camera;
    in.range = dv::RangeMeasurement{.range_m = (bp - camera.base_T_camera.translation()).norm(),
                                    .sensor_position_base_m = camera.base_T_camera.translation()};
    in.whorl = static_cast<int>(c.whorl);
    in.epoch = static_cast<int>(c.epoch);
    const dv::PerceptionResult r = dv::perceive(in);
    if (!r.found) continue;
    ++found;
    const db::AxialTruth truth = db::axial_truth(bunch, pose, camera);
    const dv::PixelRectangle ref =
        dv::measure_along_axis(db::silhouette_outline_points(db::silhouette(bunch, pose), camera),
                               k, truth.axis.direction_ideal, 0.0);
    const double depth_m = camera.to_camera(bp).z();
    const double ref_ls = dv::pixels_to_cm(ref.along_axis_px, depth_m, k);
    const double ref_ws = dv::pixels_to_cm(ref.across_axis_px, depth_m, k);
    ls.push_back(std::abs(r.spikelet_length_cm - ref_ls) / ref_ls);
    ws.push_back(std::abs(r.spikelet_width_cm - ref_ws) / ref_ws);
    as.push_back(std::abs(dv::angle_difference_deg(r.spikelet_angle_deg, ref.angle_deg)));
    bp_cm.push_back(
        dv::pixels_to_cm((r.bundling_point_px - truth.axis.bundling_point_px).norm(), depth_m, k));
    fd_cm.push_back(std::abs(r.first_fruitlet_distance_cm - truth.first_fruitlet_distance_cm));
    EXPECT_EQ(r.quality_flags, dv::quality::kOk) << "seed " << seed;
  }
  ASSERT_EQ(found, kBunches);
  const bool arched = c.epoch != db::Epoch::first;
  EXPECT_LE(median(ls), 0.015);
  EXPECT_LE(median(ws), 0.015);
  // 3rd-epoch bunches read AS up to about 1.2 degrees off (median over 150): their segmented
  // silhouette still misses the thin shaded strands of the dome (docs/vision.md).
  EXPECT_LE(median(as), c.epoch == db::Epoch::third ? 2.0 : 1.0);
  EXPECT_LE(*std::max_element(as.begin(), as.end()), 10.0);
  EXPECT_LE(median(bp_cm), arched ? 1.0 : 0.5);
  EXPECT_LE(median(fd_cm), arched ? 1.25 : 0.75);
  RecordProperty("median_ls_error", std::to_string(median(ls)));
  RecordProperty("median_ws_error", std::to_string(median(ws)));
  RecordProperty("median_as_error_deg", std::to_string(median(as)));
  RecordProperty("median_bundling_point_error_cm", std::to_string(median(bp_cm)));
  RecordProperty("median_fd_error_cm", std::to_string(median(fd_cm)));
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
  const dv::PixelRectangle ref = dv::measure_rectangle(
      db::silhouette_outline_points(db::silhouette(bunch, pose), camera), k, 0.0);
  EXPECT_GE(r.rectangle.along_axis_px, 0.97 * ref.along_axis_px);
  EXPECT_NEAR(r.rectangle.across_axis_px, ref.across_axis_px, 0.1 * ref.across_axis_px);
  EXPECT_TRUE(r.quality_flags & dv::quality::kNoSonar);
  // No colour tells fruit from strands: FD cannot be read, and says so.
  EXPECT_TRUE(r.quality_flags & dv::quality::kFirstFruitletUnmeasured);
}
