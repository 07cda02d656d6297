// The floor under the stack's frame stage: a 1280x960 bgr8 CameraFrame written with the project's
// typed Writer (the generator's path) and taken with its typed Reader (sensor-fusion's), nothing
// else running. ddsperf's ping/pong floor is half a round trip of its own sample type; this is the
// one-way time of our type through our API, to one or several reader processes.
//
//   frame_floor read  [--domain N] [--count N] [--depth D] [--reuse]   prints "receive_ms p50 P p90
//   Q n N" frame_floor write [--domain N] [--count N] [--depth D] [--readers N] [--rate HZ]
//   [--width PX --height PX]
//                                                                     prints "write_ms p50 P p90 Q
//                                                                     n N"
// Start the readers first; the writer waits until they match. Prints figures; asserts nothing.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/topics.hpp"
#include "datethin/dds/waitset.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/runtime/memory.hpp"
#include "datethin/runtime/quantile.hpp"

namespace {

using namespace datethin;

void print_quantiles(const char* what, const std::vector<double>& ms) {
  if (ms.empty()) {
    std::printf("%s n 0\n", what);
    return;
  }
  std::printf("%s p50 %.3f p90 %.3f n %zu\n", what, runtime::quantile(ms, 0.5),
              runtime::quantile(ms, 0.9), ms.size());
}

dds::Qos with_depth(dds::Qos qos, int depth) {
  if (depth > 0) dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, depth);
  return qos;
}

// reuse: the copying take, every frame deserialised into the same sample (whose pixel buffer
// Cyclone then reuses), for comparison with dds::Reader::take, which leaves the pixels where they
// arrived (in_place.hpp).
int read_frames(int domain, int count, int depth, bool reuse) {
  const dds::Participant participant(domain);
  const dds::Reader<datethin_CameraFrame> reader(
      participant, with_depth(dds::reader_qos(dds::QosProfile::sensor), depth));
  const dds::ReadCondition readable(reader.handle());
  dds::WaitSet waitset(participant.handle());
  waitset.attach(readable.handle(), 1);
  std::vector<double> receive_ms;
  dds::Owned<datethin_CameraFrame> kept;  // with --reuse
  // Ends after `count` frames, or 10 s without one (the writer gone).
  while (static_cast<int>(receive_ms.size()) < count &&
         !waitset.wait(std::chrono::seconds(10)).empty()) {
    // Stamped after the take, as a service sees the frame.
    const auto received = [&](const datethin_Header& h) {
      receive_ms.push_back(static_cast<double>(runtime::wall_now_ns() - h.wall_time_ns) * 1e-6);
    };
    if (reuse) {
      void* buffer = kept.get();
      dds_sample_info_t info;
      while (dds_take(reader.handle(), &buffer, &info, 1, 1) == 1) {
        if (info.valid_data) received(kept->header);
      }
    } else {
      for (const auto& s : reader.take(4)) {
        if (s.info.valid_data) received(s.data->header);
      }
    }
  }
  print_quantiles("receive_ms", receive_ms);
  return 0;
}

int write_frames(int domain, int count, int depth, unsigned readers, double rate_hz, int width_px,
                 int height_px) {
  const dds::Participant participant(domain);
  const dds::Writer<datethin_CameraFrame> writer(
      participant, with_depth(dds::writer_qos(dds::QosProfile::sensor), depth));
  if (!writer.wait_for_matched(readers, std::chrono::seconds(20))) {
    std::fprintf(stderr, "frame_floor: %u reader(s) did not match within 20 s\n", readers);
    return 3;
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));  // the readers' side of the match
  std::vector<std::uint8_t> pixels(
      static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px) * 3, 128);
  std::vector<double> write_ms;
  const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < count; ++i) {
    std::this_thread::sleep_until(next);
    next += period;
    datethin_CameraFrame frame{};
    frame.width_px = static_cast<std::uint32_t>(width_px);
    frame.height_px = static_cast<std::uint32_t>(height_px);
    frame.pixels._buffer = pixels.data();
    frame.pixels._length = frame.pixels._maximum = static_cast<std::uint32_t>(pixels.size());
    frame.pixels._release = false;
    frame.header.sequence_number = static_cast<std::uint64_t>(i) + 1;
    frame.header.wall_time_ns = runtime::wall_now_ns();
    const auto t0 = std::chrono::steady_clock::now();
    writer.write(frame);
    write_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  print_quantiles("write_ms", write_ms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "A CameraFrame through the project's typed DDS writer and reader, nothing else running"};
  int domain = 66;
  int count = 40;
  unsigned readers = 1;
  int depth = 0;
  bool reuse = false;
  double rate_hz = 5.6;
  int width_px = 1280;
  int height_px = 960;
  app.require_subcommand(1);
  app.fallthrough();  // --domain and --count after the subcommand too
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 230));
  app.add_option("--count", count, "frames")->check(CLI::Range(1, 100000));
  app.add_option("--depth", depth, "history depth (default: the Sensor profile's)")
      ->check(CLI::Range(1, 1000));
  auto* read = app.add_subcommand(
      "read", "take frames, print the one-way time (wall stamp to after the take)");
  read->add_flag("--reuse", reuse,
                 "the copying take, into one reused sample (default: pixels taken in place)");
  auto* write = app.add_subcommand(
      "write", "write frames once the readers match, print the write call's time");
  write->add_option("--readers", readers, "readers to wait for")->check(CLI::Range(1U, 16U));
  write->add_option("--rate", rate_hz, "frames per second")->check(CLI::Range(0.1, 1000.0));
  write->add_option("--width", width_px, "frame width, px")->check(CLI::Range(16, 4096));
  write->add_option("--height", height_px, "frame height, px")->check(CLI::Range(16, 4096));
  CLI11_PARSE(app, argc, argv);
  // As every service does (service_main): freed frame buffers are reused, not faulted in anew.
  (void)runtime::reuse_freed_memory_for_large_buffers();
  try {
    if (read->parsed()) return read_frames(domain, count, depth, reuse);
    return write_frames(domain, count, depth, readers, rate_hz, width_px, height_px);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "frame_floor: %s\n", e.what());
    return 1;
  }
}
