#include "datethin/foxglove/annotator.hpp"

namespace datethin::foxglove {

namespace {

// Frames and tasks kept for what comes after them: thousands pass, the tasks and cuts come within
// seconds of their frame.
constexpr std::size_t kKeptFrames = 256;
constexpr std::size_t kKeptTasks = 1024;

template <class Map>
void keep_at_most(Map& m, std::size_t n) {
  while (m.size() > n) m.erase(m.begin());
}

}  // namespace

std::optional<PixelPoint> project(const Eigen::Vector3d& point_m, const CameraView& camera) {
  const Eigen::Vector3d in_camera =
      camera.orientation.normalized().conjugate() * (point_m - camera.position_m);
  if (!(in_camera.z() > 1e-6)) return std::nullopt;
  return PixelPoint{camera.fx_px * in_camera.x() / in_camera.z() + camera.cx_px,
                    camera.fy_px * in_camera.y() / in_camera.z() + camera.cy_px};
}

void Annotator::on_frame(const std::string& camera_id, std::uint64_t frame_sequence,
                         CameraView camera) {
  frames_[{camera_id, frame_sequence}] = std::move(camera);
  keep_at_most(frames_, kKeptFrames);
}

std::optional<CameraAnnotations> Annotator::on_task(
    std::uint64_t task_id, const std::string& camera_id, std::uint64_t frame_sequence,
    std::int64_t capture_time_ns, const std::array<PixelPoint, 4>& box, PixelPoint bundling_point) {
  const auto frame = frames_.find({camera_id, frame_sequence});
  if (frame == frames_.end()) return std::nullopt;
  Task& task = tasks_[task_id];
  task = Task{camera_id, frame->second, {}};
  task.annotations.time_ns = capture_time_ns;
  task.annotations.box.assign(box.begin(), box.end());
  task.annotations.bundling_point = bundling_point;
  keep_at_most(tasks_, kKeptTasks);
  return CameraAnnotations{task.camera_id, task.annotations};
}

std::optional<CameraAnnotations> Annotator::on_cut(std::uint64_t task_id,
                                                   const Eigen::Vector3d& cut_m) {
  const auto task = tasks_.find(task_id);
  if (task == tasks_.end()) return std::nullopt;
  task->second.annotations.cut_point = project(cut_m, task->second.camera);
  return CameraAnnotations{task->second.camera_id, task->second.annotations};
}

}  // namespace datethin::foxglove
