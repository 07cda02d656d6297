#include "run_data.hpp"

#include <algorithm>

#include "sway.hpp"  // bunch-generator's pendulum: the formula BunchTruth.sway carries

#include "datethin/dds/contract.hpp"
#include "datethin/dds/fields.hpp"
#include "datethin/dds/geometry.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/recording/mcap_recording.hpp"

#include <set>

namespace datethin::report {
namespace {

Stamp stamp(const datethin_Header& h) {
  return {h.wall_time_ns, h.source_time_ns};
}

class Reader {
 public:
  explicit Reader(RunData& run) : run_(run) {}

  void on(const recording::Sample& s) {
    const auto* type = dds::find_topic_type(s.topic);
    if (type == nullptr) return;
    dds::ErasedSample sample(*type);
    if (!dds::deserialize_sample(*type, s.bytes, sample.get())) {
      ++run_.undecodable;
      return;
    }
    ++run_.samples_per_topic[s.topic];
    const void* p = sample.get();
    const datethin_Header* header = nullptr;  // for the transit figure
    if (s.topic == "CameraFrame") header = dispatch(p, &Reader::frame);
    if (s.topic == "SonarReading") header = dispatch(p, &Reader::sonar);
    if (s.topic == "BunchTruth") truth(*static_cast<const datethin_BunchTruth*>(p));
    if (s.topic == "TaskParameters") header = dispatch(p, &Reader::parameters);
    if (s.topic == "MetaParameters") header = dispatch(p, &Reader::meta);
    if (s.topic == "Trajectory") header = dispatch(p, &Reader::trajectory);
    if (s.topic == "TaskOutcome") header = dispatch(p, &Reader::outcome);
    if (s.topic == "ArmState") arm(*static_cast<const datethin_ArmState*>(p));
    if (header != nullptr && header->wall_time_ns > 0 &&
        s.receive_time_ns >= header->wall_time_ns) {
      run_.transit_to_recorder_ms[s.topic].push_back(
          static_cast<double>(s.receive_time_ns - header->wall_time_ns) * 1e-6);
    }
  }

 private:
  // Hands the decoded sample to its handler; returns its header.
  template <class T>
  const datethin_Header* dispatch(const void* p, void (Reader::*handler)(const T&)) {
    const T& typed = *static_cast<const T*>(p);
    (this->*handler)(typed);
    return &typed.header;
  }

  void frame(const datethin_CameraFrame& f) {
    if (run_.first_frame_wall_ns == 0 || f.header.wall_time_ns < run_.first_frame_wall_ns) {
      run_.first_frame_wall_ns = f.header.wall_time_ns;
    }
    run_.book.add_frame(
        {std::string(dds::get_string(f.camera_id)), f.frame_sequence, f.bunch_id, stamp(f.header)});
    const int whorl = static_cast<int>(dds::enum_raw(f.context.whorl));
    const int epoch = static_cast<int>(dds::enum_raw(f.context.epoch));
    // The first frame of the first bunch of each whorl x epoch.
    if (f.bunch_id == 0 || !combinations_.insert({whorl, epoch}).second) return;
    if (!dds::enum_in_range(f.encoding)) return;
    const auto encoding =
        static_cast<vision::Encoding>(dds::enum_raw(f.encoding));  // same order as the IDL
    const auto bytes = dds::view(f.pixels);
    auto decoded = vision::decode_frame({{bytes.data(), bytes.size()},
                                         static_cast<int>(f.width_px),
                                         static_cast<int>(f.height_px),
                                         encoding});
    if (!decoded.ok()) return;
    ExampleFrame e;
    e.bunch_id = f.bunch_id;
    e.frame_sequence = f.frame_sequence;
    e.whorl = whorl;
    e.epoch = epoch;
    e.bgr = decoded.bgr;
    e.grey = decoded.was_mono;
    const auto& k = f.intrinsics;
    e.intrinsics = {
        k.fx_px,
        k.fy_px,
        k.cx_px,
        k.cy_px,
        {k.distortion[0], k.distortion[1], k.distortion[2], k.distortion[3], k.distortion[4]}};
    const auto& q = f.camera_pose.orientation;
    e.base_T_camera.linear() =
        Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    e.base_T_camera.translation() = dds::to_eigen(f.camera_pose.position_m);
    run_.frames.push_back(std::move(e));
  }

  void sonar(const datethin_SonarReading& r) {
    run_.sonar[{r.bunch_id, r.frame_sequence}] = {r.range_m,
                                                  dds::to_eigen(r.sensor_pose.position_m)};
  }

  void truth(const datethin_BunchTruth& t) {
    run_.book.add_truth({t.bunch_id, static_cast<int>(dds::enum_raw(t.whorl)),
                         static_cast<int>(dds::enum_raw(t.epoch)), t.remaining_length_cm,
                         static_cast<long>(t.target_fruits_left), stamp(t.header)});
    if (t.sway.amplitude_deg != 0.0) {
      SwayRecord s;
      s.pivot_m = dds::to_eigen(t.sway.pivot_m);
      s.axis = dds::to_eigen(t.sway.axis);
      s.amplitude_deg = t.sway.amplitude_deg;
      s.period_s = t.sway.period_s;
      s.phase_rad = t.sway.phase_rad;
      s.start_time_ns = t.sway.start_time_ns;
      s.bundling_point_m = dds::to_eigen(t.bundling_point_m);
      const auto& q = t.bunch_pose.orientation;
      const Eigen::Quaterniond rotation(q.w, q.x, q.y, q.z);
      if (rotation.norm() > 1e-9)
        s.hanging_direction = -(rotation.normalized() * Eigen::Vector3d::UnitZ());
      run_.sway[t.bunch_id] = s;
    }
  }

  void parameters(const datethin_TaskParameters& p) {
    run_.book.add_parameters({p.task_id, p.revision, std::string(dds::get_string(p.camera_id)),
                              p.frame_sequence, stamp(p.header)});
    auto& g = run_.geometry[p.task_id];
    if (p.revision >= g.revisions) {
      g.revisions = p.revision;
      g.bundling_point_m = dds::to_eigen(p.bundling_point_m);
    }
  }

  void meta(const datethin_MetaParameters& m) {
    run_.book.add_meta({m.task_id, m.revision, false, stamp(m.header), m.fixed_length_cm});
    auto& newest = meta_revision_[m.task_id];
    if (m.revision >= newest) {
      newest = m.revision;
      run_.geometry[m.task_id].goal_m = dds::to_eigen(m.goal_m);
    }
  }

  void trajectory(const datethin_Trajectory& t) {
    run_.last_trajectory_wall_ns = std::max(run_.last_trajectory_wall_ns, t.header.wall_time_ns);
    run_.planned_tasks.insert(t.task_id);
    run_.book.add_trajectory({t.task_id, t.revision, t.replanned, stamp(t.header)});
    PlannedPath path;
    path.revision = t.revision;
    path.replanned = t.replanned;
    path.start_time_ns = t.start_time_ns;
    for (const auto& w : dds::view(t.waypoints))
      path.points_m.push_back(dds::to_eigen(w.position_m));
    run_.planned[t.task_id].push_back(std::move(path));
  }

  void outcome(const datethin_TaskOutcome& o) {
    OutcomeRecord r;
    r.task_id = o.task_id;
    r.revision = o.revision;
    r.done = o.status == datethin_STATUS_DONE;
    r.status = std::string(dds::enum_name(o.status));
    r.stage = std::string(dds::enum_name(o.stage));
    r.reason = std::string(dds::get_string(o.reason));
    r.bunch_id = o.bunch_id;
    r.movement_error_m = o.movement_error_m;
    r.planned_remaining_length_cm = o.planned_remaining_length_cm;
    r.achieved_remaining_length_cm = o.achieved_remaining_length_cm;
    r.true_remaining_length_cm = o.true_remaining_length_cm;
    r.fruits_left = o.fruits_left;
    r.fruits_target = o.fruits_target;
    r.stamp = stamp(o.header);
    run_.book.add_outcome(std::move(r));
    if (o.status == datethin_STATUS_DONE)
      run_.geometry[o.task_id].cut_position_m = dds::to_eigen(o.cut_position_m);
    run_.outcome_source_ns.emplace(o.task_id, o.header.source_time_ns);
  }

  void arm(const datethin_ArmState& a) {
    if (a.active_task_id == 0) return;
    run_.executed[a.active_task_id].push_back(dds::to_eigen(a.tool_pose.position_m));
    run_.executed_source_ns[a.active_task_id].push_back(a.header.source_time_ns);
  }

  RunData& run_;
  std::set<std::pair<int, int>> combinations_;
  std::map<std::uint64_t, std::uint32_t> meta_revision_;
};

}  // namespace

Eigen::Vector3d SwayRecord::at(const Eigen::Vector3d& rest_point_m, std::int64_t t_ns) const {
  generator::SwayMotion motion;
  motion.pivot_m = pivot_m;
  motion.axis = axis;
  motion.amplitude_deg = amplitude_deg;
  motion.period_s = period_s;
  motion.phase_rad = phase_rad;
  motion.start_time_ns = start_time_ns;
  return motion.pose_at(Eigen::Isometry3d::Identity(), t_ns) * rest_point_m;
}

std::optional<std::int64_t> cut_source_ns(const RunData& run, std::uint64_t task_id) {
  const auto g = run.geometry.find(task_id);
  const auto when = run.outcome_source_ns.find(task_id);
  const auto path = run.executed.find(task_id);
  const auto times = run.executed_source_ns.find(task_id);
  if (g == run.geometry.end() || !g->second.cut_position_m || path == run.executed.end() ||
      times == run.executed_source_ns.end() || path->second.empty()) {
    if (when == run.outcome_source_ns.end()) return std::nullopt;
    return when->second;
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < path->second.size(); ++i) {
    if ((path->second[i] - *g->second.cut_position_m).norm() <
        (path->second[best] - *g->second.cut_position_m).norm()) {
      best = i;
    }
  }
  return times->second[best];
}

RunData read_run(const std::string& path) {
  RunData run;
  recording::with_recording(path, [&](const auto& file) {
    dds::require_contract(file, path);
    Reader reader(run);
    file.for_each({}, 0, [&](const recording::Sample& s) {
      reader.on(s);
      return true;
    });
  });
  return run;
}

}  // namespace datethin::report
