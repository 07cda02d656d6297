// datethin-topic: list, echo, pub and hz on the stack's topics.
#include "topic_tool.hpp"

#include "datethin/dds/node.hpp"
#include "datethin/dds/waitset.hpp"
#include "datethin/runtime/memory.hpp"
#include "datethin/runtime/options.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

using namespace datethin;

int main(int argc, char** argv) {
  dds::Shutdown::install();
  (void)runtime::reuse_freed_memory_for_large_buffers();  // echo and pub may carry camera frames
  CLI::App app{"Inspect and drive the date-thinning stack's DDS topics (like `ros2 topic`)",
               "datethin-topic"};
  runtime::add_program_info(app);
  std::uint32_t domain = 0;
  std::string dds_config;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 230));
  app.add_option("--dds-config", dds_config,
                 "Cyclone DDS config file (default: $CYCLONEDDS_URI, else loopback)")
      ->check(CLI::ExistingFile);
  app.require_subcommand(1);
  app.fallthrough();  // --domain and --dds-config may also follow the subcommand

  double list_wait_s = 1.0;
  auto* list_cmd =
      app.add_subcommand("list", "topics of the contract and how many writers each has");
  list_cmd->add_option("--wait", list_wait_s, "seconds of discovery before reporting");

  topic_tool::EchoOptions echo;
  auto* echo_cmd = app.add_subcommand("echo", "print samples as JSON lines");
  echo_cmd->add_option("topic", echo.topic, "topic name")->required();
  echo_cmd->add_option("--count", echo.count, "exit after this many samples");
  echo_cmd->add_option("--timeout", echo.timeout_s,
                       "give up after this many seconds (exit 3 if --count not reached)");
  echo_cmd->add_flag("--bytes", echo.show_bytes,
                     "print image bytes (base64) instead of their size");

  topic_tool::PubOptions pub;
  auto* pub_cmd = app.add_subcommand("pub", "publish a sample given as JSON");
  pub_cmd->add_option("topic", pub.topic, "topic name")->required();
  pub_cmd
      ->add_option("json", pub.json,
                   "sample as JSON; absent fields are zero, the header is stamped")
      ->required();
  pub_cmd->add_option("--count", pub.count, "how many times");
  pub_cmd->add_option("--rate", pub.rate_hz, "samples per second")->check(CLI::PositiveNumber);
  pub_cmd->add_option("--wait-matched", pub.wait_matched, "wait for this many readers first");
  pub_cmd->add_option("--timeout", pub.timeout_s, "seconds to wait for readers");

  topic_tool::HzOptions hz;
  auto* hz_cmd = app.add_subcommand("hz", "print the receive rate once a second");
  hz_cmd->add_option("topic", hz.topic, "topic name")->required();
  hz_cmd->add_option("--duration", hz.duration_s, "stop after this many seconds");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? runtime::kExitOk : runtime::kExitUsage;
  }
  try {
    dds::apply_dds_config(dds_config);
    const dds::Participant participant(static_cast<dds_domainid_t>(domain));
    if (*list_cmd) return topic_tool::list(participant, list_wait_s, std::cout);
    if (*echo_cmd) return topic_tool::echo(participant, echo, std::cout);
    if (*pub_cmd) return topic_tool::pub(participant, pub, std::cerr);
    if (*hz_cmd) return topic_tool::hz(participant, hz, std::cout);
  } catch (const std::exception& e) {
    return runtime::exit_on_exception("datethin-topic", e, std::cerr);
  }
  return runtime::kExitUsage;
}
