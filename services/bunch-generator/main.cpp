// bunch-generator: synthetic date bunches on DDS (BunchTruth, CameraFrame, SonarReading) until each
// bunch's TaskOutcome arrives, and the offline `dataset` command.
#include "dataset_command.hpp"
#include "generator_config.hpp"
#include "generator_node.hpp"

#include "datethin/dds/service_main.hpp"

#include <iostream>

using namespace datethin;

int main(int argc, char** argv) {
  generator::ServiceOptions service;
  generator::DatasetOptions dataset;
  CLI::App* dataset_cmd = nullptr;
  return dds::service_main(
      argc, argv,
      {.name = "bunch-generator",
       .description =
           "Synthetic date bunches: ground truth, camera frames and sonar readings until every "
           "bunch's TaskOutcome arrives; `dataset` writes them offline",
       .schema = generator::config_schema(),
       .add_options =
           [&](CLI::App& app) { dataset_cmd = generator::add_command_line(app, service, dataset); },
       .offline = [&](const runtime::RuntimeOptions&,
                      const runtime::Config& config) -> std::optional<int> {
         if (*dataset_cmd) return generator::run_dataset(dataset, config, std::cerr);
         try {
           (void)generator::resolve_settings(
               config, service);  // a bad combination exits 2 before DDS starts
         } catch (const runtime::ConfigError& e) {
           std::cerr << "bunch-generator: " << e.what() << "\n";
           return runtime::kExitUsage;
         }
         return std::nullopt;
       },
       .run =
           [&](dds::ServiceNode& node, const runtime::Config& config) {
             generator::BunchGeneratorNode generator(node,
                                                     generator::resolve_settings(config, service));
             node.run();
             generator.log_pending_on_stop();
             return generator.exit_code();
           }});
}
