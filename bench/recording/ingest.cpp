// recording_ingest: the file layer of `recorder record` at saturation. Offers frame-sized samples
// (900 KiB, a 640x480 bgr8 CameraFrame) as fast as each format takes them, in the recorder's
// batches, and counts ingest = sample bytes accepted per second including a final fdatasync, with
// compression off. Beside it, the disk's sequential rate: dd bs=4M conv=fdatasync over as many
// bytes, in the same run and folder. Ratios to dd are the figures to read.
//
//   recording_ingest [--dir DIR] [--mib N] [--sample-kib K] [--batch N]
#include "datethin/recording/mcap_recording.hpp"
#include "datethin/recording/recording.hpp"

#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <regex>
#include <string>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string dir = "build/bench-ingest";
  int mib = 2048;
  int sample_kib = 900;
  int batch = 10;
};

void sync_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    (void)::fdatasync(fd);
    ::close(fd);
  }
}

// dd's own figure: bytes over seconds as dd reports them.
double dd_mib_s(const fs::path& dir, int mib) {
  const fs::path out = dir / "dd.bin";
  const std::string cmd = "dd if=/dev/zero of=" + out.string() +
                          " bs=4M count=" + std::to_string(mib / 4) + " conv=fdatasync 2>&1";
  std::string text;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p) != nullptr) text += buf;
    ::pclose(p);
  }
  fs::remove(out);
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(R"((\d+) bytes.*copied, ([0-9.]+) s)"))) return 0.0;
  return std::stod(m[1]) / (1024.0 * 1024.0) / std::stod(m[2]);
}

template <class Writer>
double ingest_mib_s(Writer& w, const fs::path& path, const Options& o) {
  w.add_topic("CameraFrame", "datethin::CameraFrame", "sensor");
  const std::size_t sample_bytes = static_cast<std::size_t>(o.sample_kib) * 1024;
  const std::size_t samples = static_cast<std::size_t>(o.mib) * 1024 * 1024 / sample_bytes;
  std::vector<datethin::recording::Sample> batch(
      static_cast<std::size_t>(o.batch),
      {"CameraFrame", 0, 0, "bench", 0, std::vector<std::uint8_t>(sample_bytes, 0x5A)});
  const auto t0 = Clock::now();
  std::size_t written = 0;
  while (written < samples) {
    for (auto& s : batch)
      s.sequence_number = ++written, s.receive_time_ns = static_cast<std::int64_t>(written);
    w.append(batch);
  }
  if constexpr (requires { w.close(); }) w.close();
  sync_file(path);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  return static_cast<double>(written * sample_bytes) / (1024.0 * 1024.0) / s;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"the recording formats' ingest at saturation, beside dd conv=fdatasync"};
  app.add_option("--dir", o.dir, "folder on the disk to measure (files are removed after)");
  app.add_option("--mib", o.mib, "MiB per format")->check(CLI::Range(64, 1 << 20));
  app.add_option("--sample-kib", o.sample_kib, "sample size")->check(CLI::Range(1, 16384));
  app.add_option("--batch", o.batch, "samples per batch (one transaction or chunk)")
      ->check(CLI::Range(1, 100000));
  CLI11_PARSE(app, argc, argv);
  const fs::path dir(o.dir);
  fs::create_directories(dir);
  std::cerr << "recording_ingest: " << o.mib << " MiB per run in " << dir << "\n";
  const double dd = dd_mib_s(dir, o.mib);
  double sqlite = 0.0, mcap = 0.0;
  {
    const fs::path p = dir / "ingest.db";
    fs::remove(p);
    datethin::recording::Writer w(p.string());
    sqlite = ingest_mib_s(w, p, o);
  }
  for (const char* suffix : {"", "-wal", "-shm"})
    fs::remove(dir / (std::string("ingest.db") + suffix));
  {
    const fs::path p = dir / "ingest.mcap";
    datethin::recording::McapWriter w(p.string(), "module datethin { };",
                                      datethin::mcap::Compression::none);
    mcap = ingest_mib_s(w, p, o);
  }
  fs::remove(dir / "ingest.mcap");
  std::printf("disk (dd bs=4M conv=fdatasync)   %8.1f MiB/s\n", dd);
  std::printf("sqlite recording                %8.1f MiB/s  %.2fx dd\n", sqlite,
              dd > 0 ? sqlite / dd : 0.0);
  std::printf("mcap recording (no compression) %8.1f MiB/s  %.2fx dd\n", mcap,
              dd > 0 ? mcap / dd : 0.0);
  return 0;
}
