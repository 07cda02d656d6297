#include "recorder.hpp"

#include "datethin/dds/contract.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/recording/mcap_recording.hpp"
#include "datethin/recording/recording.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <thread>

namespace datethin::recorder {

namespace {

std::string format_of(const recording::Reader& rec) {
  return "sqlite, version " + rec.meta("format_version").value_or("?");
}
std::string format_of(const recording::McapReader&) {
  return "mcap";
}
std::string completeness_of(const recording::Reader& rec) {
  return rec.meta("stopped_wall_ns")
             ? "yes"
             : "no (recorder did not stop cleanly; committed batches are intact)";
}
std::string completeness_of(const recording::McapReader& rec) {
  if (rec.complete()) return "yes";
  return "no (cut short, the recorder did not close it: read up to its last whole chunk)";
}

template <class Recording>
int info_of(const Recording& rec, const std::string& file, std::ostream& out) {
  const auto topics = rec.topics();
  std::int64_t first = 0, last = 0;
  std::uint64_t total = 0;
  for (const auto& t : topics) {
    if (t.count == 0) continue;
    first = first == 0 ? t.first_receive_ns : std::min(first, t.first_receive_ns);
    last = std::max(last, t.last_receive_ns);
    total += t.count;
  }
  out << "file:     " << file << "\n"
      << "size:     " << rec.file_size_bytes() << " bytes\n"
      << "format:   " << format_of(rec) << "\n"
      << "contract: " <<
      [&] {
        try {
          dds::require_contract(rec, file);
          return std::string("this build's");
        } catch (const dds::ContractError& e) {
          return std::string("another (play, export and the report refuse it): ") + e.what();
        }
      }()
      << "\n"
      << "samples:  " << total << "\n"
      << "duration: " << std::fixed << std::setprecision(3)
      << static_cast<double>(last - first) * 1e-9 << " s\n"
      << "complete: " << completeness_of(rec) << "\n\n"
      << std::left << std::setw(16) << "topic" << std::setw(28) << "type" << std::right
      << std::setw(9) << "count" << std::setw(13) << "bytes" << std::setw(10) << "received"
      << std::setw(9) << "written" << std::setw(9) << "dropped" << std::setw(9) << "dds_lost"
      << std::setw(13) << "dds_rejected"
      << "\n";
  for (const auto& t : topics) {
    out << std::left << std::setw(16) << t.name << std::setw(28) << t.type_name << std::right
        << std::setw(9) << t.count << std::setw(13) << t.bytes << std::setw(10) << t.stats.received
        << std::setw(9) << t.stats.written << std::setw(9) << t.stats.dropped << std::setw(9)
        << t.stats.dds_lost << std::setw(13) << t.stats.dds_rejected << "\n";
  }
  return 0;
}

template <class Recording>
int play_from(const Recording& rec, const dds::Participant& participant, const PlayOptions& o,
              std::ostream& log) {
  dds::require_contract(rec, o.file);
  std::map<std::string, std::unique_ptr<dds::RawWriter>> writers;
  for (const auto& t : rec.topics()) {
    if (t.count == 0) continue;
    if (!o.topics.empty() && std::find(o.topics.begin(), o.topics.end(), t.name) == o.topics.end())
      continue;
    const auto* type = dds::find_topic_type(t.name);
    if (!type) {
      log << "play: skipping topic " << t.name << ": not in this build's contract\n";
      continue;
    }
    writers[t.name] = std::make_unique<dds::RawWriter>(participant, *type);
  }
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(o.wait_timeout_s));
  for (const auto& [name, w] : writers) {
    if (o.wait_matched && !w->wait_for_matched(o.wait_matched, timeout)) {
      log << "play: " << name << ": " << w->matched() << " of " << o.wait_matched
          << " readers matched\n";
      return 3;
    }
  }
  std::uint64_t played = 0, malformed = 0;
  do {
    std::int64_t t0 = -1;
    const auto wall0 = std::chrono::steady_clock::now();
    rec.for_each(o.topics, static_cast<std::int64_t>(o.start_offset_s * 1e9),
                 [&](const recording::Sample& s) {
                   if (dds::Shutdown::requested()) return false;
                   const auto it = writers.find(s.topic);
                   if (it == writers.end()) return true;
                   if (t0 < 0) t0 = s.receive_time_ns;
                   // Original timing, scaled by the rate.
                   const auto due =
                       wall0 + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                   static_cast<double>(s.receive_time_ns - t0) / o.rate));
                   std::this_thread::sleep_until(due);
                   try {
                     it->second->write(s.bytes);
                     ++played;
                   } catch (const dds::Error& e) {
                     ++malformed;
                     log << "play: " << s.topic << " sample " << s.sequence_number << ": "
                         << e.what() << "\n";
                   }
                   return true;
                 });
  } while (o.loop && !dds::Shutdown::requested());
  for (const auto& [name, w] : writers) dds_wait_for_acks(w->handle(), DDS_SECS(2));
  log << "play: " << played << " samples published, " << malformed << " malformed skipped\n";
  return malformed ? 1 : 0;
}

}  // namespace

int info(const std::string& file, std::ostream& out) {
  return recording::with_recording(file, [&](const auto& rec) { return info_of(rec, file, out); });
}

int play(const dds::Participant& participant, const PlayOptions& o, std::ostream& log) {
  return recording::with_recording(
      o.file, [&](const auto& rec) { return play_from(rec, participant, o, log); });
}

namespace {
// Writes a CameraFrame's pixels as PNG; returns the file name or an empty string.
std::string write_png(const datethin_CameraFrame& f, const std::filesystem::path& dir,
                      std::uint64_t index) {
  const std::string name = "CameraFrame-" + std::to_string(index) + ".png";
  cv::Mat image;
  const auto w = static_cast<int>(f.width_px), h = static_cast<int>(f.height_px);
  const auto n = f.pixels._length;
  if (f.encoding == datethin_ENCODING_BGR8 && n == f.width_px * f.height_px * 3) {
    image = cv::Mat(h, w, CV_8UC3, f.pixels._buffer).clone();
  } else if (f.encoding == datethin_ENCODING_MONO8 && n == f.width_px * f.height_px) {
    image = cv::Mat(h, w, CV_8UC1, f.pixels._buffer).clone();
  } else if ((f.encoding == datethin_ENCODING_PNG || f.encoding == datethin_ENCODING_JPEG) &&
             n > 0) {
    image = cv::imdecode(cv::Mat(1, static_cast<int>(n), CV_8UC1, f.pixels._buffer),
                         cv::IMREAD_UNCHANGED);
  }
  if (image.empty()) return "";
  return cv::imwrite((dir / name).string(), image) ? name : "";
}

template <class Recording>
int export_jsonl(const Recording& rec, const std::string& file, const std::string& out_dir,
                 std::ostream& log) {
  dds::require_contract(rec, file);
  const std::filesystem::path dir(out_dir);
  std::filesystem::create_directories(dir);
  std::map<std::string, std::ofstream> outs;
  std::uint64_t exported = 0, malformed = 0, frames = 0;
  rec.for_each({}, 0, [&](const recording::Sample& s) {
    const auto* type = dds::find_topic_type(s.topic);
    if (!type) return true;
    dds::ErasedSample sample(*type);
    if (!dds::deserialize_sample(*type, s.bytes, sample.get())) {
      ++malformed;
      return true;
    }
    auto j = type->to_json(sample.get());
    if (s.topic == "CameraFrame") {
      const auto png =
          write_png(*static_cast<const datethin_CameraFrame*>(sample.get()), dir, frames++);
      j["pixels"] = png.empty() ? nlohmann::json("<undecodable>") : nlohmann::json(png);
    }
    nlohmann::json line{{"topic", s.topic},
                        {"receive_time_ns", s.receive_time_ns},
                        {"writer", s.writer},
                        {"sample", j}};
    auto& out = outs[s.topic];
    if (!out.is_open()) out.open(dir / (s.topic + ".jsonl"));
    out << line.dump() << "\n";
    ++exported;
    return true;
  });
  log << "export: " << exported << " samples to " << out_dir << " (" << frames << " frames as PNG, "
      << malformed << " malformed skipped)\n";
  return malformed ? 1 : 0;
}

}  // namespace

int export_recording(const std::string& file, const std::string& out_dir, std::ostream& log) {
  return recording::with_recording(
      file, [&](const auto& rec) { return export_jsonl(rec, file, out_dir, log); });
}

}  // namespace datethin::recorder
