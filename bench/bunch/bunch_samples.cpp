// Writes the sample images of docs/bunch-model.md and prints the per-combination outcome table
// (p13 and friends) measured over many bunches.
//   bunch_samples [out_dir=docs/img] [bunches_per_combination=1000]
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"

namespace db = datethin::bunch;

namespace {

void save(const std::filesystem::path& dir, const std::string& name, const cv::Mat& image) {
  const auto path = dir / name;
  if (!cv::imwrite(path.string(), image)) std::fprintf(stderr, "cannot write %s\n", path.c_str());
  std::printf("wrote %s\n", path.c_str());
}

// The frame figure: a bunch with its bundling point, rachis axis, cut plane and L marked.
cv::Mat annotated(const db::Bunch& bunch, const db::PinholeCamera& camera) {
  const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
  cv::Mat image = db::render_bunch(bunch, pose, camera);
  const auto px = [&](const Eigen::Vector3d& p_base) {
    const auto uv = camera.project(p_base).value_or(Eigen::Vector2d(-1, -1));
    return cv::Point(static_cast<int>(uv.x()), static_cast<int>(uv.y()));
  };
  const Eigen::Vector3d bp = db::bundling_point_base_m(bunch, pose);
  const db::AxialTruth truth = db::axial_truth(bunch, pose, camera);
  const double l_m = 0.01 * truth.remaining_length_cm;
  // Bunch frame axes at the bundling point, 15 cm long: x red, y green, z blue.
  cv::line(image, px(bp), px(bp + pose.linear() * Eigen::Vector3d(0.15, 0, 0)),
           cv::Scalar(0, 0, 255), 3, cv::LINE_AA);
  cv::line(image, px(bp), px(bp + pose.linear() * Eigen::Vector3d(0, 0.15, 0)),
           cv::Scalar(0, 160, 0), 3, cv::LINE_AA);
  cv::line(image, px(bp), px(bp + pose.linear() * Eigen::Vector3d(0, 0, 0.15)),
           cv::Scalar(255, 0, 0), 3, cv::LINE_AA);
  // L along the spikelets' axis (the exact reference's, DESIGN 4.3).
  const Eigen::Vector3d hang = truth.axis.direction_base;
  const Eigen::Vector3d goal = bp + l_m * hang;
  cv::circle(image, px(bp), 8, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  cv::line(image, px(bp), px(goal), cv::Scalar(255, 0, 255), 2, cv::LINE_AA);
  const Eigen::Vector3d side = camera.base_T_camera.linear().col(0);
  const Eigen::Vector3d across = (side - side.dot(hang) * hang).normalized();
  cv::line(image, px(goal - 0.25 * across), px(goal + 0.25 * across), cv::Scalar(255, 0, 255), 2,
           cv::LINE_AA);
  const db::CutPlane cut{goal, hang};
  char text[160];
  std::snprintf(text, sizeof text, "FL %d  L %.1f cm  fruits left %d", db::fruitlet_load(bunch),
                truth.remaining_length_cm, db::fruits_left_after_cut(bunch, pose, cut));
  cv::putText(image, text, cv::Point(30, 50), cv::FONT_HERSHEY_SIMPLEX, 1.1, cv::Scalar(20, 20, 20),
              2, cv::LINE_AA);
  cv::putText(
      image, "bunch frame at the bundling point: x red, y green, z blue; magenta: L and the cut",
      cv::Point(30, 90), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(20, 20, 20), 2, cv::LINE_AA);
  // Reference rectangle from the projected silhouette.
  const auto points = db::silhouette_outline_points(db::silhouette(bunch, pose), camera);
  const cv::RotatedRect rect = cv::minAreaRect(points);
  cv::Point2f corners[4];
  rect.points(corners);
  for (int i = 0; i < 4; ++i)
    cv::line(image, corners[i], corners[(i + 1) % 4], cv::Scalar(0, 200, 255), 2, cv::LINE_AA);
  return image;
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path dir = argc > 1 ? argv[1] : "docs/img";
  const int n = argc > 2 ? std::max(10, std::atoi(argv[2])) : 1000;
  std::filesystem::create_directories(dir);
  const db::PinholeCamera camera;
  struct Sample {
    db::Whorl whorl;
    db::Epoch epoch;
    const char* name;
  };
  const std::vector<Sample> samples{{db::Whorl::first, db::Epoch::first, "bunch-w1e1"},
                                    {db::Whorl::second, db::Epoch::third, "bunch-w2e3"}};
  for (const auto& s : samples) {
    const db::Bunch bunch = db::generate_bunch(s.whorl, s.epoch, 42);
    const Eigen::Isometry3d pose = db::default_bunch_pose(bunch, camera);
    save(dir, std::string(s.name) + "-clean.png", db::render_bunch(bunch, pose, camera));
    db::RenderOptions clutter;
    clutter.clutter = true;
    clutter.clutter_seed = 7;
    save(dir, std::string(s.name) + "-cluttered.png",
         db::render_bunch(bunch, pose, camera, clutter));
  }
  save(dir, "bunch-frames.png",
       annotated(db::generate_bunch(db::Whorl::first, db::Epoch::first, 3), camera));
  {
    // Mask of the projected silhouette next to its rendering.
    const db::Bunch bunch = db::generate_bunch(db::Whorl::first, db::Epoch::first, 42);
    const auto pose = db::default_bunch_pose(bunch, camera);
    save(dir, "bunch-w1e1-mask.png", db::silhouette_mask(db::silhouette(bunch, pose), camera));
  }

  std::printf(
      "\n| whorl | epoch | p13 thesis | mean | min | max | share in range | per-spikelet min..max "
      "| k | L mean cm | FL mean |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& set : db::table2_all()) {
    double sum = 0.0, lo = 1e9, hi = -1e9, l_sum = 0.0, fl_sum = 0.0;
    int in_range = 0;
    std::size_t spike_lo = 100000, spike_hi = 0;
    for (int i = 0; i < n; ++i) {
      const db::Bunch b =
          db::generate_bunch(set.whorl, set.epoch, static_cast<std::uint64_t>(1000003 * i + 17));
      const double m = b.parameters.p13_fruitlets_per_bottom_spikelet;
      sum += m;
      lo = std::min(lo, m);
      hi = std::max(hi, m);
      if (m >= set.p13_fruitlets_per_bottom_spikelet.a &&
          m <= set.p13_fruitlets_per_bottom_spikelet.b)
        ++in_range;
      l_sum +=
          db::remaining_length_cm(b, -Eigen::Vector3d::UnitZ());  // along the hanging direction
      fl_sum += db::fruitlet_load(b);
      for (const auto& s : b.spikelets) {
        if (s.cluster != db::Cluster::bottom) continue;
        spike_lo = std::min(spike_lo, s.fruitlets.size());
        spike_hi = std::max(spike_hi, s.fruitlets.size());
      }
    }
    std::printf("| %d | %d | %s | %.1f | %.1f | %.1f | %.0f %% | %zu..%zu | %d | %.1f | %.0f |\n",
                static_cast<int>(set.whorl), static_cast<int>(set.epoch),
                set.p13_fruitlets_per_bottom_spikelet.to_string().c_str(), sum / n, lo, hi,
                100.0 * in_range / n, spike_lo, spike_hi, set.kept_fruitlets_per_bottom_spikelet,
                l_sum / n, fl_sum / n);
  }
  return 0;
}
