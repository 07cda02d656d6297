#include "dataset_command.hpp"

#include "datethin/bunch/dataset.hpp"
#include "datethin/runtime/options.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <string>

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
           << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "] " << percent << "% " << done << "/"
           << total << " bunches" << std::flush;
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

}  // namespace

int run_dataset(const DatasetOptions& options, const runtime::Config& config, std::ostream& err) {
  const std::filesystem::path out_dir(options.out_dir);
  std::error_code ec;
  if (std::filesystem::exists(out_dir, ec) && !std::filesystem::is_directory(out_dir, ec)) {
    err << "bunch-generator dataset: --out " << out_dir.string() << " exists and is not a directory\n";
    return runtime::kExitUsage;
  }
  bunch::DatasetConfig dataset;
  dataset.whorl = *bunch::whorl_from_int(options.whorl);  // CLI checked 1..3
  dataset.epoch = *bunch::epoch_from_int(options.epoch);
  dataset.count = options.count;
  dataset.seed = options.seed;
  dataset.first_bunch_id = options.first_id;
  dataset.out_dir = out_dir;
  dataset.images = !options.images ? bunch::ImageMode::none
                                   : (options.clutter ? bunch::ImageMode::cluttered : bunch::ImageMode::clean);
  dataset.threads = options.threads;
  dataset.camera = camera_from_config(config, options.width_px.value_or(static_cast<int>(config.integer("frame_width_px"))),
                                      options.height_px.value_or(static_cast<int>(config.integer("frame_height_px"))));

  ProgressBar bar(err, ::isatty(STDERR_FILENO) == 1);
  const auto started = std::chrono::steady_clock::now();
  bunch::DatasetSummary summary;
  try {
    summary = bunch::write_dataset(dataset, [&bar](int done, int total) { bar.update(done, total); });
  } catch (const std::exception& e) {
    err << "\nbunch-generator dataset: " << e.what() << "\n";
    return runtime::kExitFailure;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  char line[256];
  std::snprintf(line, sizeof line, "bunch-generator dataset: %d bunches, %d images, whorl %d epoch %d, seed %llu -> %s (%.2f s)\n",
                summary.bunches, summary.images, options.whorl, options.epoch,
                static_cast<unsigned long long>(options.seed), summary.csv_path.string().c_str(), seconds);
  err << line;
  return runtime::kExitOk;
}

}  // namespace datethin::generator
