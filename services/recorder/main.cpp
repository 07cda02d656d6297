// recorder: record any set of topics into an SQLite recording; info, play and export it.
#include "recorder.hpp"

#include "datethin/dds/service_main.hpp"

#include <iostream>

using namespace datethin;

namespace {

// The subcommands and what they were given.
struct Commands {
  recorder::RecordOptions rec;
  recorder::PlayOptions play;
  std::string info_file;
  recorder::ExportOptions export_options;
  bool all = false;
  CLI::App* record_cmd = nullptr;
  CLI::App* info_cmd = nullptr;
  CLI::App* play_cmd = nullptr;
  CLI::App* export_cmd = nullptr;
};

void add_record_and_info(CLI::App& app, Commands& c) {
  c.record_cmd = app.add_subcommand("record", "record topics until stopped (SIGINT) or --duration");
  c.record_cmd->add_option("--out", c.rec.out, "recording file")->required();
  c.record_cmd->add_option("--topics", c.rec.topics, "topics to record (comma separated)")
      ->delimiter(',');
  c.record_cmd->add_flag("--all", c.all, "record every topic (the default)");
  c.record_cmd->add_option("--exclude", c.rec.exclude, "topics not to record")->delimiter(',');
  c.record_cmd->add_option("--duration", c.rec.duration_s, "stop after this many seconds");
  c.record_cmd
      ->add_option("--format", c.rec.format,
                   "sqlite (default: each sample's writer and 64-bit sequence, SQL) or mcap "
                   "(what Foxglove and the MCAP tools open; README, recorder)")
      ->check(CLI::IsMember({"sqlite", "mcap"}));
  c.record_cmd
      ->add_option("--compression", c.rec.compression,
                   "mcap chunks: zstd (default), lz4, none (the ingest bench's)")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));

  c.info_cmd = app.add_subcommand("info", "topics, types, counts, time span, size, per-topic loss");
  c.info_cmd->add_option("file", c.info_file, "recording file")->required();
}

void add_play_and_export(CLI::App& app, Commands& c) {
  c.play_cmd = app.add_subcommand("play", "republish a recording with its original timing");
  c.play_cmd->add_option("file", c.play.file, "recording file")->required();
  c.play_cmd->add_option("--rate", c.play.rate, "speed factor")->check(CLI::PositiveNumber);
  c.play_cmd->add_flag("--loop", c.play.loop, "start again at the end");
  c.play_cmd->add_option("--start-offset", c.play.start_offset_s, "skip this many seconds");
  c.play_cmd->add_option("--topics", c.play.topics, "only these topics")->delimiter(',');
  c.play_cmd->add_option("--wait-matched", c.play.wait_matched,
                         "wait for this many readers per topic");
  c.play_cmd->add_option("--wait-timeout", c.play.wait_timeout_s, "seconds to wait for readers");

  c.export_cmd = app.add_subcommand(
      "export", "JSON lines per topic with camera frames as PNG, or one MCAP file (--format mcap)");
  auto& e = c.export_options;
  c.export_cmd->add_option("file", e.file, "recording file")->required();
  c.export_cmd->add_option("--out", e.out, "output folder (jsonl) or file (mcap)")->required();
  c.export_cmd->add_option("--format", e.format, "jsonl (default) or mcap")
      ->check(CLI::IsMember({"jsonl", "mcap"}));
  c.export_cmd->add_option("--compression", e.compression, "mcap chunks: zstd (default), lz4, none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
}

// info, export and play run without a service node; record only checks its topics here.
std::optional<int> run_offline(const Commands& c, const runtime::RuntimeOptions& options) {
  try {
    if (*c.info_cmd) return recorder::info(c.info_file, std::cout);
    if (*c.export_cmd) {
      const auto& e = c.export_options;
      return e.format == "mcap" ? recorder::export_mcap(e, std::cerr)
                                : recorder::export_recording(e.file, e.out, std::cerr);
    }
    if (*c.play_cmd) {
      const dds::Participant participant(static_cast<dds_domainid_t>(options.domain_id));
      return recorder::play(participant, c.play, std::cerr);
    }
    if (!*c.record_cmd) {
      std::cerr << "recorder: a command is required: record, info, play or export (see "
                   "--help)\n";
      return runtime::kExitUsage;
    }
    (void)recorder::select_topics(c.rec.topics, c.rec.exclude);  // unknown names: usage error
  } catch (const std::exception& e) {
    return runtime::exit_on_exception("recorder", e, std::cerr);
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  Commands c;
  return dds::service_main(
      argc, argv,
      {
          .name = "recorder",
          .description =
              "Record topics into a recording (SQLite or MCAP), report on it, replay it, export it",
          .schema = runtime::ConfigSchema()
                        .number("batch_period_s", 0.1, "seconds per write transaction", 0.01, 10.0)
                        .number("max_queued_mib", 128.0,
                                "MiB of samples waiting for the disk; beyond it a sample is "
                                "dropped and counted",
                                1.0, 65536.0),
          .add_options =
              [&](CLI::App& app) {
                app.require_subcommand(0, 1);
                add_record_and_info(app, c);
                add_play_and_export(app, c);
              },
          .offline = [&](const runtime::RuntimeOptions& options, const runtime::Config&)
              -> std::optional<int> { return run_offline(c, options); },
          .run =
              [&](dds::ServiceNode& node, const runtime::Config& config) {
                c.rec.batch_period_s = config.number("batch_period_s");
                c.rec.max_queued_mib = config.number("max_queued_mib");
                return recorder::record(node, c.rec);
              },
      });
}
