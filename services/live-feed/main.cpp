// datethin-live-feed: real frames (image directory, video file, camera device) and sonar readings
// (CSV) onto CameraFrame and SonarReading, without bunch ids, for sensor-fusion and the stack after
// it.
#include <iostream>
#include <map>
#include <memory>

#include "datethin/dds/service_main.hpp"
#include "feed_node.hpp"

using namespace datethin;

int main(int argc, char** argv) {
  live::FeedOptions options;
  std::optional<live::FeedSettings> settings;
  std::unique_ptr<live::FrameSource> source;
  std::map<std::uint64_t, live::SonarRow> sonar;
  return dds::service_main(
      argc, argv,
      {.name = "datethin-live-feed",
       .description =
           "Publishes CameraFrame from a directory of images, a video file or a camera device, and "
           "SonarReading from a CSV file, for sensor-fusion (docs/vision.md, section Live feed)",
       .schema = live::config_schema(),
       .add_options = [&](CLI::App& app) { live::add_command_line(app, options); },
       .offline = [&](const runtime::RuntimeOptions&,
                      const runtime::Config& config) -> std::optional<int> {
         // Everything that can be wrong with the inputs exits 2 before DDS starts.
         try {
           settings = live::resolve_settings(config, options);
           if (!options.images_dir.empty())
             source = live::open_image_directory(options.images_dir, settings->encoding);
           if (!options.video_file.empty())
             source = live::open_video(options.video_file, settings->encoding);
           if (!options.device.empty())
             source = live::open_device(options.device, settings->encoding);
           if (!options.sonar_csv.empty())
             sonar = live::read_sonar_log(options.sonar_csv, settings->load_error_fraction);
         } catch (const std::exception& e) {
           std::cerr << "datethin-live-feed: " << e.what() << "\n";
           return runtime::kExitUsage;
         }
         return std::nullopt;
       },
       .run =
           [&](dds::ServiceNode& node, const runtime::Config&) {
             live::LiveFeedNode feed(node, *settings, std::move(source), std::move(sonar));
             node.run();
             return feed.exit_code();
           }});
}
