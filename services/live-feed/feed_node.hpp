#pragma once
// The live feed on DDS: publishes a CameraFrame per source frame at --rate (bunch_id 0, the
// operator's capture context, the configured intrinsics and camera pose) and, just before each
// frame, the SonarReading of its CSV row (bunch_id 0, the frame's sequence), so sensor-fusion pairs
// them by time. Ends after the last frame and --linger.
#include <cstdint>
#include <map>
#include <memory>

#include "datethin/dds/node.hpp"
#include "feed_settings.hpp"
#include "frame_source.hpp"
#include "sonar_log.hpp"

namespace datethin::live {

class LiveFeedNode {
 public:
  LiveFeedNode(dds::ServiceNode& node, FeedSettings settings, std::unique_ptr<FrameSource> source,
               std::map<std::uint64_t, SonarRow> sonar);
  /// 0 when at least one frame was published (or stopped by a signal), 1 when none could be.
  [[nodiscard]] int exit_code() const;

 private:
  void tick();
  bool ready_to_start();
  void publish_next();
  void finish(const std::string& why);

  dds::ServiceNode& node_;
  FeedSettings settings_;
  std::unique_ptr<FrameSource> source_;
  std::map<std::uint64_t, SonarRow> sonar_;
  const dds::Writer<datethin_CameraFrame>& frame_writer_;
  const dds::Writer<datethin_SonarReading>& sonar_writer_;
  bool started_{false};
  bool finished_{false};
  std::int64_t start_ns_{};
  std::int64_t finished_ns_{};
  std::int64_t next_wait_log_ns_{};
  std::uint64_t sequence_{0};
  std::uint64_t published_{0};
  std::size_t skipped_reported_{0};
};

}  // namespace datethin::live
