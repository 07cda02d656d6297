// recorder: record any set of topics into an SQLite recording; info, play and export it.
#include "recorder.hpp"

#include "datethin/dds/service_main.hpp"

#include <iostream>

using namespace datethin;

int main(int argc, char** argv) {
  recorder::RecordOptions rec;
  recorder::PlayOptions play;
  std::string info_file, export_file, export_dir;
  bool all = false;
  CLI::App* record_cmd = nullptr;
  CLI::App* info_cmd = nullptr;
  CLI::App* play_cmd = nullptr;
  CLI::App* export_cmd = nullptr;

  return dds::service_main(
      argc, argv,
      {
          .name = "recorder",
          .description =
              "Record topics into an SQLite recording (WAL), report on it, replay it, export it",
          .schema = runtime::ConfigSchema()
                        .number("batch_period_s", 0.1, "seconds per write transaction", 0.01, 10.0)
                        .number("max_queued_mib", 128.0,
                                "MiB of samples waiting for the disk; beyond it a sample is "
                                "dropped and counted",
                                1.0, 65536.0),
          .add_options =
              [&](CLI::App& app) {
                app.require_subcommand(0, 1);
                record_cmd = app.add_subcommand(
                    "record", "record topics until stopped (SIGINT) or --duration");
                record_cmd->add_option("--out", rec.out, "recording file")->required();
                record_cmd->add_option("--topics", rec.topics, "topics to record (comma separated)")
                    ->delimiter(',');
                record_cmd->add_flag("--all", all, "record every topic (the default)");
                record_cmd->add_option("--exclude", rec.exclude, "topics not to record")
                    ->delimiter(',');
                record_cmd->add_option("--duration", rec.duration_s,
                                       "stop after this many seconds");

                info_cmd = app.add_subcommand(
                    "info", "topics, types, counts, time span, size, per-topic loss");
                info_cmd->add_option("file", info_file, "recording file")->required();

                play_cmd =
                    app.add_subcommand("play", "republish a recording with its original timing");
                play_cmd->add_option("file", play.file, "recording file")->required();
                play_cmd->add_option("--rate", play.rate, "speed factor")
                    ->check(CLI::PositiveNumber);
                play_cmd->add_flag("--loop", play.loop, "start again at the end");
                play_cmd->add_option("--start-offset", play.start_offset_s,
                                     "skip this many seconds");
                play_cmd->add_option("--topics", play.topics, "only these topics")->delimiter(',');
                play_cmd->add_option("--wait-matched", play.wait_matched,
                                     "wait for this many readers per topic");
                play_cmd->add_option("--wait-timeout", play.wait_timeout_s,
                                     "seconds to wait for readers");

                export_cmd =
                    app.add_subcommand("export", "JSON lines per topic, camera frames as PNG");
                export_cmd->add_option("file", export_file, "recording file")->required();
                export_cmd->add_option("--out", export_dir, "output folder")->required();
              },
          .offline = [&](const runtime::RuntimeOptions& options,
                         const runtime::Config&) -> std::optional<int> {
            try {
              if (*info_cmd) return recorder::info(info_file, std::cout);
              if (*export_cmd)
                return recorder::export_recording(export_file, export_dir, std::cerr);
              if (*play_cmd) {
                const dds::Participant participant(static_cast<dds_domainid_t>(options.domain_id));
                return recorder::play(participant, play, std::cerr);
              }
              if (!*record_cmd) {
                std::cerr << "recorder: a command is required: record, info, play or export (see "
                             "--help)\n";
                return runtime::kExitUsage;
              }
              (void)recorder::select_topics(rec.topics, rec.exclude);  // unknown names: usage error
            } catch (const std::invalid_argument& e) {
              std::cerr << "recorder: " << e.what() << "\n";
              return runtime::kExitUsage;
            } catch (const std::exception& e) {
              std::cerr << "recorder: " << e.what() << "\n";
              return runtime::kExitFailure;
            }
            return std::nullopt;
          },
          .run =
              [&](dds::ServiceNode& node, const runtime::Config& config) {
                rec.batch_period_s = config.number("batch_period_s");
                rec.max_queued_mib = config.number("max_queued_mib");
                return recorder::record(node, rec);
              },
      });
}
