// arm-sim: one HP6-class arm following Trajectory samples; ArmState, TaskOutcome, and SimClock
// when it runs faster than real time (--rate-factor).
#include "arm_node.hpp"

#include "datethin/dds/service_main.hpp"

using namespace datethin;

int main(int argc, char** argv) {
  std::string arm_id;
  double rate_factor = 1.0;
  const CLI::Option* rate_factor_option = nullptr;
  const auto owns_clock = [&] {
    return rate_factor_option != nullptr && rate_factor_option->count() > 0;
  };

  return dds::service_main(
      argc, argv,
      {.name = "arm-sim",
       .description =
           "One simulated HP6-class arm: Trajectory in; ArmState, TaskOutcome (and SimClock) out",
       .schema = armsim::config_schema(),
       .add_options =
           [&](CLI::App& app) {
             app.add_option("--arm-id", arm_id, "this arm's id (default: the instance name)");
             rate_factor_option = app.add_option("--rate-factor", rate_factor,
                                                 "run this many simulated seconds per wall second; "
                                                 "arm-sim then owns the clock and "
                                                 "publishes SimClock")
                                      ->check(CLI::Range(0.01, 1000.0));
           },
       .offline = {},
       .run =
           [&](dds::ServiceNode& node, const runtime::Config& config) {
             armsim::ArmOptions options;
             options.arm_id = arm_id;
             if (owns_clock()) options.rate_factor = rate_factor;
             armsim::ArmNode arm(node, config, options);
             return node.run();
           },
       .owns_clock = owns_clock});
}
