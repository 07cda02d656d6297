// arm-sim: one HP6-class arm following Trajectory samples; ArmState, TaskOutcome, and SimClock
// when it runs faster than real time (--rate-factor).
#include "arm_node.hpp"

#include "datethin/dds/service_main.hpp"

#include <cstring>
#include <string_view>

using namespace datethin;

namespace {
// ServiceDefinition.owns_clock is fixed before the command line is parsed, so look for the flag
// that decides it first; CLI11 then parses and checks its value as usual.
bool rate_factor_given(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a(argv[i]);
    if (a == "--rate-factor" || a.starts_with("--rate-factor=")) return true;
  }
  return false;
}
}  // namespace

int main(int argc, char** argv) {
  std::string arm_id;
  double rate_factor = 1.0;
  const bool owns_clock = rate_factor_given(argc, argv);

  return dds::service_main(argc, argv, {
      .name = "arm-sim",
      .description = "One simulated HP6-class arm: Trajectory in; ArmState, TaskOutcome (and SimClock) out",
      .schema = armsim::config_schema(),
      .add_options =
          [&](CLI::App& app) {
            app.add_option("--arm-id", arm_id, "this arm's id (default: the instance name)");
            app.add_option("--rate-factor", rate_factor,
                           "run this many simulated seconds per wall second; arm-sim then owns the clock and "
                           "publishes SimClock")
                ->check(CLI::Range(0.01, 1000.0));
          },
      .offline = {},
      .run =
          [&](dds::ServiceNode& node, const runtime::Config& config) {
            armsim::ArmOptions options;
            options.arm_id = arm_id;
            if (owns_clock) options.rate_factor = rate_factor;
            armsim::ArmNode arm(node, config, options);
            return node.run();
          },
      .owns_clock = owns_clock});
}
