#pragma once
// What the bridge shows beyond the contract topics, worked out from their samples: each camera's
// frames as foxglove.CompressedImage (JPEG), the box, bundling point and cut point on them as
// foxglove.ImageAnnotations, and each arm's tool path (planned against executed, with the goal) as
// a foxglove.SceneUpdate. No DDS: typed samples in, messages out, time passed in.

#include "datethin/foxglove/annotator.hpp"
#include "datethin/foxglove/images.hpp"
#include "datethin/foxglove/scene.hpp"

#include "datethin.h"

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace datethin::bridge {

struct LiveMessage {
  std::string topic;  // "/camera/cam-1/image/compressed"
  std::string json;
};

// Asked before a message is made: whether anyone wants `topic` (a channel of `schema`). The
// asker learns of every topic this way, wanted or not, so it can advertise it.
using Wanted = std::function<bool(const std::string& topic, const foxglove::Schema& schema)>;

[[nodiscard]] std::string image_topic(const std::string& camera_id);
[[nodiscard]] std::string annotations_topic(const std::string& camera_id);
[[nodiscard]] std::string tool_paths_topic(const std::string& arm_id);
// The short name a topic above is counted by in ServiceStatus ("image.cam-1", "tool_paths.arm-1";
// a counter's name has 48 characters); any other topic is its own.
[[nodiscard]] std::string counter_name(const std::string& topic);

class LiveViews {
 public:
  // JPEG quality of frames that come raw (bgr8, mono8); JPEG and PNG frames pass as they are.
  explicit LiveViews(int jpeg_quality = 80) : jpeg_quality_(jpeg_quality) {}

  // The frame as a CompressedImage with one field beyond Foxglove's, source_wall_time_ns (the
  // frame's header wall time, for the frame-to-page latency). Nullopt when not wanted or when
  // the pixels do not match the frame's size and encoding.
  std::optional<LiveMessage> on_frame(const datethin_CameraFrame& f, const Wanted& wanted);
  std::optional<LiveMessage> on_task(const datethin_TaskParameters& t, const Wanted& wanted);
  std::optional<LiveMessage> on_meta(const datethin_MetaParameters& m, const Wanted& wanted);
  void on_trajectory(const datethin_Trajectory& t);
  // The arm's scene at most every `kScenePeriodNs` (and at once when its task changes).
  std::optional<LiveMessage> on_arm_state(const datethin_ArmState& s, std::int64_t wall_now_ns,
                                          const Wanted& wanted);

  static constexpr std::int64_t kScenePeriodNs = 100'000'000;

 private:
  struct Plan {
    std::vector<foxglove::Point3> path;
    foxglove::Point3 goal;
  };
  struct Arm {
    std::uint64_t task_id = 0;
    std::vector<foxglove::Point3> executed;
    std::int64_t last_scene_ns = 0;
  };
  std::optional<LiveMessage> annotations(const std::optional<foxglove::CameraAnnotations>& a,
                                         const Wanted& wanted) const;

  int jpeg_quality_;
  foxglove::Annotator annotator_;
  std::map<std::uint64_t, Plan> plans_;  // by task id, the newest few
  std::map<std::string, Arm> arms_;
};

}  // namespace datethin::bridge
