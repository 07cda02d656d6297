#include "datethin/bunch/dataset.hpp"
#include "datethin/bunch/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/ground_truth.hpp"

namespace datethin::bunch {
namespace {

std::string number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

}  // namespace

std::uint64_t bunch_seed(std::uint64_t dataset_seed, std::uint64_t index) {
  return mix_seed(mix_seed(dataset_seed) + index);
}

BunchRecord make_record(std::uint64_t bunch_id, const Bunch& bunch,
                        const Eigen::Isometry3d& base_T_bunch, const PinholeCamera& camera) {
  BunchRecord record;
  record.bunch_id = bunch_id;
  record.seed = bunch.seed;
  record.whorl = bunch.whorl;
  record.epoch = bunch.epoch;
  record.parameters = bunch.parameters;
  record.fruitlet_load = fruitlet_load(bunch);
  record.axial = axial_truth(bunch, base_T_bunch, camera);
  record.bundling_point_base_m = bundling_point_base_m(bunch, base_T_bunch);
  return record;
}

std::string csv_header() {
  return "bunch_id,seed,whorl,epoch,"
         "p1_rachis_width_cm,p2_rachis_depth_cm,p3_viewed_rachis_length_cm,p4_hidden_rachis_length_"
         "cm,"
         "p5_rachis_tilt_deg,p6_spikelet_count,p7_cluster_count,"
         "p8_bottom_offset_fraction,p8_middle_offset_fraction,p8_top_offset_fraction,"
         "p9_bottom_share,p9_middle_share,p9_top_share,"
         "p10_spikelet_length_cm,p11_spikelet_radius_cm,p12_clamp_width_cm,p13_fruitlets_per_"
         "bottom_spikelet,"
         "p14_first_fruitlet_distance_cm,p15_fruitlet_radius_cm,p16_mean_fruitlet_gap_cm,"
         "p17_fallout_probability,p18_bending,"
         "fruitlet_load,remaining_length_cm,first_fruitlet_distance_cm,target_fruits_left,"
         "bundling_point_x_m,bundling_point_y_m,bundling_point_z_m";
}

std::string csv_row(const BunchRecord& r) {
  const auto& p = r.parameters;
  std::string row = std::to_string(r.bunch_id) + "," + std::to_string(r.seed) + "," +
                    std::to_string(static_cast<int>(r.whorl)) + "," +
                    std::to_string(static_cast<int>(r.epoch));
  const auto add = [&row](const std::string& s) {
    row += ',';
    row += s;
  };
  add(number(p.p1_rachis_width_cm));
  add(number(p.p2_rachis_depth_cm));
  add(number(p.p3_viewed_rachis_length_cm));
  add(number(p.p4_hidden_rachis_length_cm));
  add(number(p.p5_rachis_tilt_deg));
  add(std::to_string(p.p6_spikelet_count));
  add(std::to_string(p.p7_cluster_count));
  for (double v : p.p8_cluster_offset_fraction) add(number(v));
  for (double v : p.p9_cluster_share) add(number(v));
  add(number(p.p10_spikelet_length_cm));
  add(number(p.p11_spikelet_radius_cm));
  add(number(p.p12_clamp_width_cm));
  add(number(p.p13_fruitlets_per_bottom_spikelet));
  add(number(p.p14_first_fruitlet_distance_cm));
  add(number(p.p15_fruitlet_radius_cm));
  add(number(p.p16_mean_fruitlet_gap_cm));
  add(number(p.p17_fallout_probability));
  add(number(p.p18_bending));
  add(std::to_string(r.fruitlet_load));
  add(number(r.axial.remaining_length_cm));
  add(number(r.axial.first_fruitlet_distance_cm));
  add(std::to_string(r.axial.target_fruits_left));
  add(number(r.bundling_point_base_m.x()));
  add(number(r.bundling_point_base_m.y()));
  add(number(r.bundling_point_base_m.z()));
  return row;
}

DatasetSummary write_dataset(const DatasetConfig& config, const DatasetProgress& progress) {
  if (config.count < 0) throw std::runtime_error("dataset: negative bunch count");
  std::filesystem::create_directories(config.out_dir);
  const int total = config.count;
  const int threads = worker_count(config.threads, total);

  std::vector<std::string> rows(static_cast<std::size_t>(total));
  std::atomic<int> images{0};
  const auto make_worker = [&]() {
    return [&, renderer = BunchRenderer(), image = cv::Mat()](int i) mutable {
      const auto index = static_cast<std::uint64_t>(i);
      const std::uint64_t id = config.first_bunch_id + index;
      const Bunch bunch =
          generate_bunch(config.whorl, config.epoch, bunch_seed(config.seed, index), config.rules);
      const Eigen::Isometry3d pose = default_bunch_pose(bunch, config.camera);
      rows[static_cast<std::size_t>(i)] = csv_row(make_record(id, bunch, pose, config.camera));
      if (config.images == ImageMode::none) return;
      RenderOptions options;
      options.clutter = config.images == ImageMode::cluttered;
      options.clutter_seed = mix_seed(bunch.seed ^ 0xBAC6A0D5ULL);
      renderer.render(bunch, pose, config.camera, options, image);
      char name[64];
      std::snprintf(name, sizeof name, "bunch_%06llu.png", static_cast<unsigned long long>(id));
      if (!cv::imwrite((config.out_dir / name).string(), image)) {
        throw std::runtime_error("dataset: cannot write " + (config.out_dir / name).string());
      }
      images.fetch_add(1);
    };
  };
  parallel_for(total, threads, make_worker, progress);

  DatasetSummary summary;
  summary.csv_path = config.out_dir / "bunches.csv";
  std::ofstream csv(summary.csv_path, std::ios::binary | std::ios::trunc);
  if (!csv) throw std::runtime_error("dataset: cannot write " + summary.csv_path.string());
  csv << csv_header() << '\n';
  for (const auto& row : rows) csv << row << '\n';
  csv.flush();
  if (!csv) throw std::runtime_error("dataset: write failed for " + summary.csv_path.string());
  summary.bunches = total;
  summary.images = images.load();
  return summary;
}

}  // namespace datethin::bunch
