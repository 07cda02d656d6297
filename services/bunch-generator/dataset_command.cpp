#include "dataset_command.hpp"

#include "datethin/bunch/dataset.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/bunch/parallel.hpp"
#include "datethin/bunch/sonar.hpp"
#include "datethin/runtime/options.hpp"
#include "datethin/vision/draw.hpp"
#include "datethin/vision/perception.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

namespace datethin::generator {
namespace {

// Redraws one line in place on a terminal; in a log file (not a tty) writes a line per 10 %
// instead of thousands of carriage returns.
class ProgressBar {
 public:
  ProgressBar(std::ostream& out, bool interactive) : out_(out), interactive_(interactive) {}
  void update(int done, int total) {
    const int percent = total > 0 ? done * 100 / total : 100;
    if (interactive_) {
      if (percent == last_percent_ && done != total) return;
      constexpr int kWidth = 40;
      const int filled = percent * kWidth / 100;
      out_ << "\rdataset [" << std::string(static_cast<std::size_t>(filled), '#')
           << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "] " << percent << "% "
           << done << "/" << total << " bunches" << std::flush;
      if (done == total) out_ << "\n";
    } else {
      if (percent / 10 == last_percent_ / 10 && done != total) return;
      out_ << "dataset " << percent << "% " << done << "/" << total << " bunches\n" << std::flush;
    }
    last_percent_ = percent;
  }

 private:
  std::ostream& out_;
  bool interactive_;
  int last_percent_ = -1;
};

std::string number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

std::string file_name(const char* prefix, std::uint64_t id) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06llu.png", prefix, static_cast<unsigned long long>(id));
  return name;
}

vision::CameraIntrinsics intrinsics_of(const bunch::PinholeCamera& camera) {
  return {camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, {}};
}

// The exact reference of AS, LS and WS (DESIGN 4.3): the projected 3-D silhouette's box along the
// reference axis, in cm at the true bundling point's depth.
struct ExactReference {
  vision::PixelRectangle box;
  double length_cm{};
  double width_cm{};
};

ExactReference exact_reference(const bunch::Bunch& built, const Eigen::Isometry3d& pose,
                               const bunch::PinholeCamera& camera,
                               const bunch::ReferenceAxis& axis) {
  const vision::CameraIntrinsics k = intrinsics_of(camera);
  ExactReference out;
  out.box = vision::measure_along_axis(
      bunch::silhouette_outline_points(bunch::silhouette(built, pose), camera), k,
      axis.direction_ideal, 0.0);
  const double depth_m = camera.to_camera(pose.translation()).z();
  out.length_cm = vision::pixels_to_cm(out.box.along_axis_px, depth_m, k);
  out.width_cm = vision::pixels_to_cm(out.box.across_axis_px, depth_m, k);
  return out;
}

struct PerceivedRow {
  std::string text;
  bool flagged{false};
  bool missing{false};
  int images{0};
};

// One bunch: render, sonar, perception, row; the pictures when asked for.
PerceivedRow perceive_bunch(const PerceptionDatasetConfig& config, std::uint64_t index,
                            bunch::BunchRenderer& renderer, cv::Mat& image) {
  const std::uint64_t id = config.first_bunch_id + index;
  const bunch::Bunch built = bunch::generate_bunch(
      config.whorl, config.epoch, bunch::bunch_seed(config.seed, index), config.rules);
  const Eigen::Isometry3d pose =
      bunch::default_bunch_pose(built, config.camera, config.bunch_distance_m);
  bunch::RenderOptions options;
  options.clutter = config.clutter;
  options.clutter_seed = bunch::mix_seed(built.seed ^ kClutterSalt);
  renderer.render(built, pose, config.camera, options, image);

  // The live generator's first reading of this bunch: sonar beside the camera, same axes.
  bunch::SonarConfig sonar;
  sonar.base_T_sonar = config.camera.base_T_camera;
  sonar.load_relative_error = config.sonar_load_error_fraction;
  sonar.range_error_m = config.sonar_range_error_m;
  bunch::Engine sonar_noise(bunch::mix_seed(built.seed ^ kSonarSalt));
  const bunch::SonarReading reading = bunch::read_sonar(built, pose, sonar, sonar_noise);

  // What sensor-fusion does with a CameraFrame and its SonarReading (fusion_node.cpp process()).
  vision::PerceptionInput input;
  input.bgr = image;
  input.intrinsics = intrinsics_of(config.camera);
  input.base_T_camera = config.camera.base_T_camera;
  input.range = vision::RangeMeasurement{
      .range_m = reading.range_m, .sensor_position_base_m = sonar.base_T_sonar.translation()};
  input.whorl = static_cast<int>(config.whorl);  // the capture context a CameraFrame carries
  input.epoch = static_cast<int>(config.epoch);
  const vision::PerceptionResult r = vision::perceive(input);

  const bunch::BunchRecord record = bunch::make_record(id, built, pose, config.camera);
  const ExactReference reference = exact_reference(built, pose, config.camera, record.axial.axis);
  PerceivedRow row;
  row.text = bunch::csv_row(record);
  const auto add = [&row](const std::string& s) {
    row.text += ',';
    row.text += s;
  };
  add(number(reading.fruitlet_load_estimate));
  add(number(r.spikelet_length_cm));
  add(number(r.spikelet_width_cm));
  add(number(r.spikelet_angle_deg));
  add(number(r.first_fruitlet_distance_cm));
  add(number(record.axial.remaining_length_cm));
  add(std::to_string(r.quality_flags));
  add(number(reading.range_m));
  add(number(r.bundling_point_px.x()));
  add(number(r.bundling_point_px.y()));
  add(number(r.bundling_point_base_m.x()));
  add(number(r.bundling_point_base_m.y()));
  add(number(r.bundling_point_base_m.z()));
  add(std::to_string(r.spikelet_pixels));
  add(number(reference.box.angle_deg));
  add(number(reference.length_cm));
  add(number(reference.width_cm));
  add(number(record.axial.first_fruitlet_distance_cm));
  row.flagged = r.quality_flags != vision::quality::kOk;
  row.missing = !r.found;

  const auto write = [&config](const std::string& name, const cv::Mat& picture) {
    const std::filesystem::path path = config.out_dir / name;
    if (!cv::imwrite(path.string(), picture))
      throw std::runtime_error("dataset: cannot write " + path.string());
  };
  if (config.images) {
    write(file_name("bunch", id), image);
    ++row.images;
  }
  if (config.debug_images) {
    write(file_name("debug", id), vision::draw_result(image, r, &reference.box));
    ++row.images;
  }
  return row;
}

void write_rows(const std::filesystem::path& path, const std::vector<PerceivedRow>& rows,
                std::size_t begin, std::size_t end) {
  std::ofstream csv(path, std::ios::binary | std::ios::trunc);
  if (!csv) throw std::runtime_error("dataset: cannot write " + path.string());
  csv << perception_csv_header() << '\n';
  for (std::size_t i = begin; i < end; ++i) csv << rows[i].text << '\n';
  csv.flush();
  if (!csv) throw std::runtime_error("dataset: write failed for " + path.string());
}

}  // namespace

std::string perception_csv_header() {
  return bunch::csv_header() +
         ",FL,LS,WS,AS,FD,L,quality_flags,range_m,bundling_point_u_px,bundling_point_v_px,"
         "perceived_bundling_point_x_m,perceived_bundling_point_y_m,perceived_bundling_point_z_m,"
         "spikelet_pixels,"
         "true_AS,true_LS,true_WS,true_FD";
}

PerceptionDatasetSummary write_perception_dataset(const PerceptionDatasetConfig& config,
                                                  const std::function<void(int, int)>& progress) {
  if (config.train_count < 0 || config.test_count < 0)
    throw std::runtime_error("dataset: negative row count");
  std::filesystem::create_directories(config.out_dir);
  const int total = config.train_count + config.test_count;
  std::vector<PerceivedRow> rows(static_cast<std::size_t>(total));
  const auto make_worker = [&]() {
    return [&, renderer = bunch::BunchRenderer(), image = cv::Mat()](int i) mutable {
      rows[static_cast<std::size_t>(i)] =
          perceive_bunch(config, static_cast<std::uint64_t>(i), renderer, image);
    };
  };
  bunch::parallel_for(total, bunch::worker_count(config.threads, total), make_worker, progress);

  PerceptionDatasetSummary summary;
  summary.train_csv = config.out_dir / "train.csv";
  summary.test_csv = config.out_dir / "test.csv";
  const auto split = static_cast<std::size_t>(config.train_count);
  write_rows(summary.train_csv, rows, 0, split);
  write_rows(summary.test_csv, rows, split, rows.size());
  summary.rows = total;
  for (const auto& row : rows) {
    summary.flagged += row.flagged ? 1 : 0;
    summary.missing += row.missing ? 1 : 0;
    summary.images += row.images;
  }
  return summary;
}

namespace {

int ground_truth_dataset(const DatasetOptions& options, const bunch::PinholeCamera& camera,
                         const bunch::GeometryRules& rules, ProgressBar& bar, std::ostream& err) {
  if (options.clutter && !options.images) {
    err << "bunch-generator dataset: --clutter with --count needs --images (bunches.csv has no "
           "image columns)\n";
    return runtime::kExitUsage;
  }
  bunch::DatasetConfig dataset;
  dataset.whorl = *bunch::whorl_from_int(options.whorl);  // CLI checked 1..3
  dataset.epoch = *bunch::epoch_from_int(options.epoch);
  dataset.count = options.count;
  dataset.seed = options.seed;
  dataset.first_bunch_id = options.first_id;
  dataset.out_dir = options.out_dir;
  dataset.images = !options.images
                       ? bunch::ImageMode::none
                       : (options.clutter ? bunch::ImageMode::cluttered : bunch::ImageMode::clean);
  dataset.threads = options.threads;
  dataset.camera = camera;
  dataset.rules = rules;
  const auto started = std::chrono::steady_clock::now();
  const bunch::DatasetSummary summary =
      bunch::write_dataset(dataset, [&bar](int done, int total) { bar.update(done, total); });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  char line[512];
  std::snprintf(line, sizeof line,
                "bunch-generator dataset: %d bunches, %d images, whorl %d epoch %d, seed %llu -> "
                "%s (%.2f s)\n",
                summary.bunches, summary.images, options.whorl, options.epoch,
                static_cast<unsigned long long>(options.seed), summary.csv_path.string().c_str(),
                seconds);
  err << line;
  return runtime::kExitOk;
}

int thesis_dataset(const DatasetOptions& options, const runtime::Config& config,
                   const bunch::PinholeCamera& camera, const bunch::GeometryRules& rules,
                   ProgressBar& bar, std::ostream& err) {
  if (options.train + options.test < 1) {
    err << "bunch-generator dataset: --train and --test are both 0, nothing to write\n";
    return runtime::kExitUsage;
  }
  PerceptionDatasetConfig dataset;
  dataset.whorl = *bunch::whorl_from_int(options.whorl);
  dataset.epoch = *bunch::epoch_from_int(options.epoch);
  dataset.train_count = options.train;
  dataset.test_count = options.test;
  dataset.seed = options.seed;
  dataset.first_bunch_id = options.first_id;
  dataset.out_dir = options.out_dir;
  dataset.clutter = options.clutter;
  dataset.images = options.images;
  dataset.debug_images = options.debug_images;
  dataset.threads = options.threads;
  dataset.camera = camera;
  dataset.rules = rules;
  dataset.bunch_distance_m = config.number("bunch_distance_m");
  dataset.sonar_load_error_fraction = config.number("sonar_load_error_fraction");
  dataset.sonar_range_error_m = config.number("sonar_range_error_m");
  const auto started = std::chrono::steady_clock::now();
  const PerceptionDatasetSummary summary =
      write_perception_dataset(dataset, [&bar](int done, int total) { bar.update(done, total); });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  char line[1024];
  std::snprintf(line, sizeof line,
                "bunch-generator dataset: %d train + %d test rows (%d flagged, %d without a bunch "
                "found), %d images, "
                "whorl %d epoch %d, seed %llu, %dx%d%s -> %s, %s (%.2f s)\n",
                options.train, options.test, summary.flagged, summary.missing, summary.images,
                options.whorl, options.epoch, static_cast<unsigned long long>(options.seed),
                camera.width_px, camera.height_px, options.clutter ? " cluttered" : "",
                summary.train_csv.string().c_str(), summary.test_csv.string().c_str(), seconds);
  err << line;
  return runtime::kExitOk;
}

}  // namespace

int run_dataset(const DatasetOptions& options, const runtime::Config& config, std::ostream& err) {
  const std::filesystem::path out_dir(options.out_dir);
  std::error_code ec;
  if (std::filesystem::exists(out_dir, ec) && !std::filesystem::is_directory(out_dir, ec)) {
    err << "bunch-generator dataset: --out " << out_dir.string()
        << " exists and is not a directory\n";
    return runtime::kExitUsage;
  }
  const bunch::PinholeCamera camera = camera_from_config(
      config, options.width_px.value_or(static_cast<int>(config.integer("frame_width_px"))),
      options.height_px.value_or(static_cast<int>(config.integer("frame_height_px"))));
  ProgressBar bar(err, ::isatty(STDERR_FILENO) == 1);
  try {
    bunch::GeometryRules rules;
    rules.first_fruitlet =
        first_fruitlet_reading(options.first_fruitlet.value_or(config.string("first_fruitlet")));
    return options.count > 0 ? ground_truth_dataset(options, camera, rules, bar, err)
                             : thesis_dataset(options, config, camera, rules, bar, err);
  } catch (const std::exception& e) {
    err << "\nbunch-generator dataset: " << e.what() << "\n";
    return runtime::kExitFailure;
  }
}

}  // namespace datethin::generator
