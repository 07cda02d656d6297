#pragma once
// Feeding a running service bad samples in a topic test (the bad_input_*_test.cpp files, one per
// input topic; the consuming service runs alone in its own domain, a table of bad samples goes in
// one at a time, each must be refused with a reason that names the problem and counted in
// ServiceStatus, and the next good sample must give the normal output): the numeric fields of a
// sample by path (so NaN and infinity reach every one of them, table-driven from the IDL field
// lists), the service's refusals read back from its log one by one, and its ServiceStatus counters.
#include "datethin/dds/error.hpp"
#include "datethin/dds/fields.hpp"
#include "datethin/dds/sample.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace datethin::testkit {

namespace detail {
template <class T>
struct IsCharArray : std::false_type {};
template <std::size_t N>
struct IsCharArray<char[N]> : std::true_type {};

// Collects (path, address) of every double in a sample; of a sequence only element [0], which
// names the element's fields once ("waypoints[0].t_s").
struct DoubleFields {
  std::string path;
  std::vector<std::pair<std::string, double*>>* out;
  template <class F>
  void operator()(const char* name, F& f) {
    visit(path.empty() ? std::string(name) : path + "." + name, f);
  }
  template <class F>
  void visit(const std::string& here, F& f) {
    if constexpr (std::is_same_v<F, double>) {
      out->emplace_back(here, &f);
    } else if constexpr (std::is_array_v<F> && !IsCharArray<F>::value) {
      for (std::size_t i = 0; i < std::extent_v<F>; ++i)
        visit(here + "[" + std::to_string(i) + "]", f[i]);
    } else if constexpr (dds::DdsSequence<F>) {
      if (f._length > 0) visit(here + "[0]", f._buffer[0]);
    } else if constexpr (dds::HasFields<F>) {
      DoubleFields inner{here, out};
      dds::visit_fields(inner, f);
    }
  }
};
}  // namespace detail

// Every double field of `sample` by path, in IDL order (sequence fields: their first element).
template <class T>
std::vector<std::pair<std::string, double*>> double_fields(T& sample) {
  std::vector<std::pair<std::string, double*>> out;
  detail::DoubleFields visitor{"", &out};
  dds::visit_fields(visitor, sample);
  return out;
}

// Sets the double at `path` (a path double_fields gives); fails the test when there is none.
template <class T>
void set_double(T& sample, const std::string& path, double value) {
  for (auto& [p, address] : double_fields(sample)) {
    if (p == path) {
      *address = value;
      return;
    }
  }
  ADD_FAILURE() << "no double field " << path;
}

// One bad sample: what is wrong (for the failure message), a fragment its refusal reason must
// hold, and the change that spoils a good sample.
template <class T>
struct BadCase {
  std::string what;
  std::string reason;
  std::function<void(T&)> spoil;
};

// A NaN and a +infinity case for every double field of `good` (paths as double_fields gives).
template <class T>
std::vector<BadCase<T>> non_finite_cases(T& good) {
  std::vector<BadCase<T>> cases;
  for (const auto& [path, address] : double_fields(good)) {
    (void)address;
    for (const double bad :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      cases.push_back({path + " = " + std::to_string(bad), path,
                       [path = path, bad](T& s) { set_double(s, path, bad); }});
    }
  }
  return cases;
}

// The reasons of the service's `"rejected input" input=TOPIC` log lines, in order. Only whole
// lines: the last one may still be being written (a reason read then would be cut short).
inline std::vector<std::string> rejected_reasons(const Process& service, std::string_view topic) {
  const std::string marker = "\"rejected input\" input=" + std::string(topic) + " reason=";
  std::vector<std::string> reasons;
  std::stringstream log(service.stderr_text());
  for (std::string line; std::getline(log, line);) {
    if (log.eof()) break;  // no newline after it yet
    const auto at = line.find(marker);
    if (at != std::string::npos) reasons.push_back(line.substr(at + marker.size()));
  }
  return reasons;
}

// Waits until the service has logged `count` refusals of `topic` (a log line is what a refusal
// leaves at once; ServiceStatus follows at its 1 Hz period).
inline bool wait_rejections(const Process& service, std::string_view topic, std::size_t count,
                            std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (rejected_reasons(service, topic).size() < count) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// Publishes each case (`publish(case)` builds a fresh good sample, spoils it and writes it), one
// at a time: waits for its refusal in the log and checks the reason names the problem. Returns
// how many were sent. The `unsendable` cases must be refused by the DDS writer itself (it throws
// dds::Error: no reader ever gets them). Use with ASSERT_NO_FATAL_FAILURE.
template <class T>
std::size_t expect_each_rejected(const Process& service, std::string_view topic,
                                 const std::vector<BadCase<T>>& cases,
                                 const std::function<void(const BadCase<T>&)>& publish,
                                 const std::vector<BadCase<T>>& unsendable = {}) {
#if !defined(__SANITIZE_ADDRESS__)
  // Not under ASan: Cyclone leaks its serialisation buffer when it refuses a sample (LeakSanitizer
  // reports it in libddsc at exit).
  for (const BadCase<T>& c : unsendable)
    EXPECT_THROW(publish(c), dds::Error) << topic << ": " << c.what;
#else
  (void)unsendable;
#endif
  std::size_t before = rejected_reasons(service, topic).size();
  for (const BadCase<T>& c : cases) {
    publish(c);
    EXPECT_TRUE(wait_rejections(service, topic, before + 1))
        << topic << ": not refused: " << c.what;
    const auto reasons = rejected_reasons(service, topic);
    if (reasons.size() != before + 1) {
      ADD_FAILURE() << topic << ": " << c.what << " gave " << reasons.size() - before
                    << " refusals";
      return cases.size();
    }
    EXPECT_THAT(reasons.back(), testing::HasSubstr(c.reason))
        << topic << ": " << c.what << ": reason " << reasons.back() << " does not name '"
        << c.reason << "'";
    ++before;
  }
  return cases.size();
}

// The first ServiceStatus of `service` for which `done` holds (nullopt when none came in time).
inline std::optional<dds::Owned<datethin_ServiceStatus>> wait_status(
    Probe<datethin_ServiceStatus>& status, std::string_view service,
    const std::function<bool(const datethin_ServiceStatus&)>& done,
    std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  auto got = status.collect(
      [&](const auto& v) {
        return !v.empty() && dds::get_string(v.back()->service) == service && done(*v.back());
      },
      timeout);
  if (got.empty() || dds::get_string(got.back()->service) != service || !done(*got.back()))
    return std::nullopt;
  return std::move(got.back());
}

// Writes an out-of-range raw value into an IDL enum field (what a foreign writer can send).
template <class E>
void set_raw(E& field, std::uint32_t raw) {
  static_assert(sizeof(E) == sizeof raw);
  std::memcpy(&field, &raw, sizeof raw);
}

// The end of every test: ServiceStatus of `service` says exactly `rejected` refusals, the last
// naming `last_reason`, and the named counters hold their values; the service still runs and
// stops cleanly.
inline void expect_status_and_clean_stop(
    Process& service, Probe<datethin_ServiceStatus>& status, const std::string& name,
    std::uint64_t rejected, const std::string& last_reason,
    const std::vector<std::pair<std::string, std::uint64_t>>& counters = {}) {
  const auto st = wait_status(status, name, [&](const datethin_ServiceStatus& s) {
    bool all = s.rejected >= rejected;
    for (const auto& [c, v] : counters) all = all && counter(s, c) >= v;
    return all;
  });
  ASSERT_TRUE(st.has_value()) << name << ": no ServiceStatus with " << rejected << " rejected\n"
                              << service.stderr_text();
  EXPECT_EQ((*st)->rejected, rejected);
  EXPECT_THAT(std::string(dds::get_string((*st)->last_error)), testing::HasSubstr(last_reason))
      << dds::get_string((*st)->last_error);
  for (const auto& [c, v] : counters) EXPECT_EQ(counter(**st, c), v) << c;
  EXPECT_TRUE(service.running()) << service.stderr_text();
  const ExitStatus stopped = service.stop();
  EXPECT_TRUE(stopped.exited);
  EXPECT_EQ(stopped.code, 0) << service.stderr_text();
}

// The refusals logged so far for `topic` and one more, whose reason must name `fragment`.
inline void expect_one_more_rejection(const Process& service, const char* topic, std::size_t& count,
                                      const std::string& fragment) {
  ASSERT_TRUE(wait_rejections(service, topic, ++count))
      << topic << ": no refusal naming " << fragment;
  const auto reasons = rejected_reasons(service, topic);
  ASSERT_EQ(reasons.size(), count);
  EXPECT_THAT(reasons.back(), testing::HasSubstr(fragment));
}

}  // namespace datethin::testkit
