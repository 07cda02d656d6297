// recording_ingest: the file layer of `recorder record` at saturation. Offers frame-sized samples
// (900 KiB, a 640x480 bgr8 CameraFrame) as fast as each format takes them, in the recorder's
// batches, and counts ingest = sample bytes accepted per second including a final fdatasync, with
// compression off. Beside it, the disk's sequential rate: dd bs=4M conv=fdatasync over as many
// bytes, in the same run and folder. Ratios to dd are the figures to read: this machine's disk sits
// behind a host cache, so dd alone varies twofold between runs; each round measures dd and both
// formats back to back, and the median of the rounds' ratios is the figure.
//
//   recording_ingest [--dir DIR] [--mib N] [--sample-kib K] [--batch N] [--rounds R]
#include "datethin/recording/mcap_recording.hpp"
#include "datethin/recording/recording.hpp"
#include "datethin/runtime/quantile.hpp"

#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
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
  int rounds = 3;
};

double median(std::vector<double> v) {
  return datethin::runtime::quantile(std::move(v), 0.5);
}

struct Round {
  double dd = 0.0, sqlite = 0.0, mcap = 0.0;  // MiB/s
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

Round measure_round(const fs::path& dir, const Options& o) {
  Round r;
  r.dd = dd_mib_s(dir, o.mib);
  {
    const fs::path p = dir / "ingest.db";
    datethin::recording::Writer w(p.string());
    r.sqlite = ingest_mib_s(w, p, o);
  }
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    fs::remove(dir / (std::string("ingest.db") + suffix));
  {
    const fs::path p = dir / "ingest.mcap";
    datethin::recording::McapWriter w(p.string(), "module datethin { };",
                                      datethin::mcap::Compression::none);
    r.mcap = ingest_mib_s(w, p, o);
  }
  fs::remove(dir / "ingest.mcap");
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"the recording formats' ingest at saturation, beside dd conv=fdatasync"};
  app.add_option("--dir", o.dir, "folder on the disk to measure (files are removed after)");
  app.add_option("--mib", o.mib, "MiB per format and round")->check(CLI::Range(64, 1 << 20));
  app.add_option("--sample-kib", o.sample_kib, "sample size")->check(CLI::Range(1, 16384));
  app.add_option("--batch", o.batch, "samples per batch (one transaction or chunk)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--rounds", o.rounds, "rounds of dd, SQLite, MCAP")->check(CLI::Range(1, 100));
  CLI11_PARSE(app, argc, argv);
  const fs::path dir(o.dir);
  fs::create_directories(dir);
  std::cerr << "recording_ingest: " << o.rounds << " rounds of " << o.mib << " MiB per format in "
            << dir << "\n";
  std::printf("round  dd MiB/s  sqlite MiB/s (x dd)  mcap MiB/s (x dd)\n");
  std::vector<double> sqlite_ratio, mcap_ratio;
  for (int i = 1; i <= o.rounds; ++i) {
    const Round r = measure_round(dir, o);
    const double sq = r.dd > 0 ? r.sqlite / r.dd : 0.0, mc = r.dd > 0 ? r.mcap / r.dd : 0.0;
    sqlite_ratio.push_back(sq);
    mcap_ratio.push_back(mc);
    std::printf("%5d  %8.1f  %12.1f (%.2fx)  %10.1f (%.2fx)\n", i, r.dd, r.sqlite, sq, r.mcap, mc);
    std::fflush(stdout);
  }
  std::printf("median ingest / dd: sqlite %.2fx, mcap (no compression) %.2fx\n",
              median(sqlite_ratio), median(mcap_ratio));
  return 0;
}
