// meta-mapper: learned mapping from task parameters to DMP meta parameters. It maps TaskParameters
// and ThrowRequest to MetaParameters with the models of a directory. The offline tools that make
// those models are datethin-learn's; meta-mapper's old subcommands stay a while as aliases that
// say where the command went.
#include "commands.hpp"
#include "mapper_node.hpp"

#include "datethin/dds/service_main.hpp"

#include <iostream>

using namespace datethin;

int main(int argc, char** argv) {
  learn::Commands commands("meta-mapper");
  std::string models_dir;
  return dds::service_main(
      argc, argv,
      {
          .name = "meta-mapper",
          .description = "Task parameters in, DMP meta parameters out (learned models; "
                         "datethin-learn trains them)",
          .schema = mapper::config_schema(),
          .add_options =
              [&](CLI::App& app) {
                app.add_option("--models", models_dir,
                               "model directory (overrides the config's model_dir)");
                commands.add_to(app, argc, argv);
              },
          .offline = [&](const runtime::RuntimeOptions&,
                         const runtime::Config&) -> std::optional<int> {
            if (const auto command = commands.chosen()) {
              std::cerr << "meta-mapper: `meta-mapper " << *command << "` is now `datethin-learn "
                        << *command << "`; this alias will go\n";
            }
            return commands.run(std::cout, std::cerr);
          },
          .partitioned = true,
          .run =
              [&](dds::ServiceNode& node, const runtime::Config& config) {
                // Models first: a bad file stops the service before it joins the task chain.
                mapper::MapperNode mapper(node, config,
                                          mapper::load_models(models_dir, config, node.log()));
                return node.run();
              },
      });
}
