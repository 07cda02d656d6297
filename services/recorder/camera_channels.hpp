#pragma once
// The camera frames of a recording as Foxglove images, and what perception and the mapper found in
// them as image annotations on the same camera: a channel pair per camera, so Foxglove's Image
// panel shows each frame with the spikelets' box, the bundling point and the planned cut point.

#include "datethin/foxglove/annotator.hpp"
#include "datethin/mcap/writer.hpp"

#include "datethin.h"

#include <cstdint>
#include <map>
#include <string>

namespace datethin::recorder {

class CameraChannels {
 public:
  explicit CameraChannels(mcap::Writer& out) : out_(out) {}

  // Each sample at its log time (the recorder's receive time).
  void on_frame(const datethin_CameraFrame& f, std::uint64_t log_time_ns);
  void on_task(const datethin_TaskParameters& t, std::uint64_t log_time_ns);
  void on_meta(const datethin_MetaParameters& m, std::uint64_t log_time_ns);

  [[nodiscard]] std::uint64_t images() const { return images_; }
  [[nodiscard]] std::uint64_t annotations() const { return annotations_; }

 private:
  std::uint16_t channel(const std::string& topic, const std::string& schema_name,
                        const std::string& camera_id);
  void write_annotations(const foxglove::CameraAnnotations& a, std::uint64_t log_time_ns);

  mcap::Writer& out_;
  std::map<std::string, std::uint16_t> schemas_, channels_;
  foxglove::Annotator annotator_;
  std::uint64_t images_ = 0, annotations_ = 0;
};

}  // namespace datethin::recorder
