#pragma once
// sensor-fusion alone in a leased domain for its bad-input tests, and encoded frames to feed it.
#include "datethin/dds/sample.hpp"
#include "probe.hpp"
#include "process.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <memory>
#include <tuple>
#include <vector>

namespace datethin::testkit {

inline std::shared_ptr<std::vector<std::uint8_t>> encoded(const cv::Mat& image, const char* ext) {
  auto out = std::make_shared<std::vector<std::uint8_t>>();
  cv::imencode(ext, image, *out);
  return out;
}

// Borrows `bytes` (kept alive by the case) as the frame's pixels.
inline void use_pixels(datethin_CameraFrame& f,
                       const std::shared_ptr<std::vector<std::uint8_t>>& bytes) {
  dds::borrow(f.pixels, bytes->data(), bytes->size());
}

// sensor-fusion alone in a leased domain, with the test's frame and sonar writers and its
// TaskParameters and ServiceStatus probes (the CameraFrame and SonarReading tests).
struct FusionUnderTest {
  DomainLease domain;
  const dds::Participant participant{domain.id()};
  dds::Writer<datethin_CameraFrame> frames{participant};
  dds::Writer<datethin_SonarReading> sonars{participant};
  Probe<datethin_TaskParameters> parameters{participant};
  Probe<datethin_ServiceStatus> status{participant};
  Process fusion{bin_path("sensor-fusion"), {}, domain.id()};

  void wait_until_matched() {
    ASSERT_TRUE(frames.wait_for_matched(1, std::chrono::seconds(20))) << fusion.stderr_text();
    ASSERT_TRUE(sonars.wait_for_matched(1, std::chrono::seconds(20)));
    ASSERT_TRUE(parameters.reader().wait_for_matched(1, std::chrono::seconds(20)));
  }
  auto endpoints() { return std::tie(frames, sonars, parameters, status, fusion); }
};

}  // namespace datethin::testkit
