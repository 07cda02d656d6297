#include "topic_tool.hpp"

#include "datethin/dds/json.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/waitset.hpp"
#include "datethin/runtime/clock.hpp"

#include <chrono>
#include <cstring>
#include <deque>
#include <iomanip>
#include <iostream>
#include <memory>
#include <thread>

namespace datethin::topic_tool {
namespace {

const dds::TopicTypeInfo& topic_or_throw(const std::string& name) {
  if (const auto* t = dds::find_topic_type(name)) return *t;
  std::string known;
  for (const auto& t : dds::topic_types())
    known += (known.empty() ? "" : ", ") + std::string(t.name);
  throw std::invalid_argument("unknown topic '" + name + "' (topics: " + known + ")");
}

void elide_bytes(nlohmann::json& j) {
  // Octet sequences are base64 strings; replace long ones with their size.
  if (j.is_object()) {
    for (auto& [k, v] : j.items()) {
      if (v.is_string() && v.get_ref<const std::string&>().size() > 256 && k == "pixels") {
        v = "<" + std::to_string(v.get_ref<const std::string&>().size() / 4 * 3) +
            " bytes, --bytes to show>";
      } else {
        elide_bytes(v);
      }
    }
  } else if (j.is_array()) {
    for (auto& v : j) elide_bytes(v);
  }
}

// Waits on `reader` for data, a shutdown, or `timeout`.
bool wait_for_data(const dds::Participant& p, dds_entity_t reader,
                   std::chrono::nanoseconds timeout) {
  dds::WaitSet ws(p.handle());
  dds::ReadCondition rc(reader);
  dds::GuardCondition stop(p.handle());
  ws.attach(rc.handle(), 1);
  ws.attach(stop.handle(), 0);
  const int id = dds::Shutdown::add_guard(stop.handle());
  const auto triggered = ws.wait(timeout);
  dds::Shutdown::remove_guard(id);
  for (auto t : triggered) {
    if (t == 1) return true;
  }
  return false;
}

}  // namespace

int list(const dds::Participant& participant, double wait_s, std::ostream& out) {
  std::vector<std::unique_ptr<dds::RawReader>> readers;
  for (const auto& t : dds::topic_types())
    readers.push_back(std::make_unique<dds::RawReader>(participant, t));
  // Let discovery run, then report how many writers each topic has.
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (std::chrono::steady_clock::now() < until && !dds::Shutdown::requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  out << std::left << std::setw(16) << "topic" << std::setw(30) << "type" << std::setw(11) << "qos"
      << "writers\n";
  for (const auto& r : readers) {
    const auto& t = r->topic().type();
    out << std::setw(16) << t.name << std::setw(30) << t.descriptor->m_typename << std::setw(11)
        << dds::to_string(t.profile) << r->matched() << "\n";
  }
  return 0;
}

int echo(const dds::Participant& participant, const EchoOptions& o, std::ostream& out) {
  const auto& type = topic_or_throw(o.topic);
  dds::RawReader reader(participant, type);
  std::uint64_t printed = 0;
  const auto deadline = o.timeout_s > 0 ? std::chrono::steady_clock::now() +
                                              std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                  std::chrono::duration<double>(o.timeout_s))
                                        : std::chrono::steady_clock::time_point::max();
  while (!dds::Shutdown::requested() && (o.count == 0 || printed < o.count)) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return o.count == 0 ? 0 : 3;  // 3: timed out before --count samples
    const auto left =
        deadline == std::chrono::steady_clock::time_point::max()
            ? std::chrono::nanoseconds(std::chrono::seconds(1))
            : std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::seconds(1));
    if (!wait_for_data(participant, reader.handle(), left)) continue;
    for (const auto& s : reader.take()) {
      dds::ErasedSample sample(type);
      if (!type.descriptor || !dds::deserialize_sample(type, s.bytes, sample.get())) continue;
      auto j = type.to_json(sample.get());
      if (!o.show_bytes) elide_bytes(j);
      out << j.dump() << "\n" << std::flush;
      if (o.count && ++printed >= o.count) break;
    }
  }
  return 0;
}

int pub(const dds::Participant& participant, const PubOptions& o, std::ostream& err) {
  const auto& type = topic_or_throw(o.topic);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(o.json);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e400
    err << "pub: sample is not valid JSON: " << e.what() << "\n";
    return 2;
  }
  dds::ErasedSample sample(type);
  try {
    type.from_json(j, sample.get());
  } catch (const dds::JsonError& e) {
    err << "pub: " << o.topic << ": " << e.what() << "\n";
    return 2;
  }
  dds::RawWriter writer(participant, type);
  if (o.wait_matched > 0 &&
      !writer.wait_for_matched(o.wait_matched, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                   std::chrono::duration<double>(o.timeout_s)))) {
    err << "pub: " << o.topic << ": " << writer.matched() << " of " << o.wait_matched
        << " readers matched within " << o.timeout_s << " s\n";
    return 3;
  }
  // Every topic type starts with a Header; stamp it unless the caller gave one.
  auto* header = static_cast<datethin_Header*>(sample.get());
  const bool stamp = !j.contains("header");
  if (stamp) dds::set_string(header->producer, "datethin-topic");
  const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(1.0 / o.rate_hz));
  auto next = std::chrono::steady_clock::now();
  for (std::uint64_t i = 0; i < o.count && !dds::Shutdown::requested(); ++i) {
    if (stamp) {
      header->sequence_number = i + 1;
      header->source_time_ns = header->wall_time_ns = runtime::wall_now_ns();
    }
    dds::check(dds_write(writer.handle(), sample.get()), "write");
    next += period;
    std::this_thread::sleep_until(next);
  }
  // Reliable samples still in flight are delivered while the writer lives.
  dds_wait_for_acks(writer.handle(), static_cast<dds_duration_t>(o.linger_s * 1e9));
  return 0;
}

int hz(const dds::Participant& participant, const HzOptions& o, std::ostream& out) {
  const auto& type = topic_or_throw(o.topic);
  dds::RawReader reader(participant, type);
  std::deque<std::int64_t> arrivals;  // monotonic ns, last 10 s
  const auto start = std::chrono::steady_clock::now();
  auto next_report = start + std::chrono::seconds(1);
  std::uint64_t total = 0;
  while (!dds::Shutdown::requested()) {
    const auto now = std::chrono::steady_clock::now();
    if (o.duration_s > 0 && now - start >= std::chrono::duration<double>(o.duration_s)) break;
    if (wait_for_data(
            participant, reader.handle(),
            std::max<std::chrono::nanoseconds>(next_report - now, std::chrono::nanoseconds(0)))) {
      for (const auto& s : reader.take()) {
        (void)s;
        arrivals.push_back(runtime::monotonic_now_ns());
        ++total;
      }
    }
    if (std::chrono::steady_clock::now() >= next_report) {
      const auto t = runtime::monotonic_now_ns();
      while (!arrivals.empty() && arrivals.front() < t - 10'000'000'000LL) arrivals.pop_front();
      double rate = 0.0;
      if (arrivals.size() >= 2) {
        rate = static_cast<double>(arrivals.size() - 1) /
               (static_cast<double>(arrivals.back() - arrivals.front()) * 1e-9);
      }
      out << "topic=" << o.topic << " rate_hz=" << std::fixed << std::setprecision(2) << rate
          << " window_samples=" << arrivals.size() << " total=" << total << "\n"
          << std::flush;
      next_report += std::chrono::seconds(1);
    }
  }
  return 0;
}

}  // namespace datethin::topic_tool
