#include "mapper_logic.hpp"

#include "datethin/dds/checks.hpp"
#include "datethin/dds/geometry.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/dds/task_outcome.hpp"

#include <fmt/format.h>
#include <utility>

namespace datethin::mapper {

namespace {
runtime::Refusal refused_input(std::string reason) {
  return {runtime::Stage::mapper, runtime::RefusalCode::invalid_input, std::move(reason)};
}
// Raw values (checked known before): WHORL_UNKNOWN = 0, WHORL_1 = 1, ...
int whorl_number(const datethin_Whorl& w) {
  return static_cast<int>(dds::enum_raw(w));
}
int epoch_number(const datethin_Epoch& e) {
  return static_cast<int>(dds::enum_raw(e));
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ",") + s;
  return out;
}

// The MetaParameters fields every mapped task has (ids, model, domain flag); inputs outside the
// model's training ranges are counted and logged, and the task goes on (in_domain = false).
template <class Mapped>
datethin_MetaParameters meta_of(const char* what, std::uint64_t task_id, std::uint32_t revision,
                                datethin_TaskKind kind, const Mapped& r, MapperEvents& events) {
  if (!r.in_domain) {
    events.counters.emplace_back("out_of_domain");
    events.log.push_back(
        {runtime::LogLine::Level::warn,
         fmt::format("\"{} outside the training ranges\" task_id={} inputs={} model_id={}", what,
                     task_id, join(r.out_of_domain), r.model_id)});
  }
  datethin_MetaParameters m{};
  m.task_id = task_id;
  m.revision = revision;
  m.kind = kind;
  dds::set_string(m.model_id, r.model_id);
  m.in_domain = r.in_domain;
  return m;
}

ThinningInput thinning_input(const datethin_TaskParameters& t) {
  ThinningInput in;
  in.whorl = whorl_number(t.whorl);
  in.epoch = epoch_number(t.epoch);
  in.fruitlet_load = t.fruitlet_load;
  in.spikelet_length_cm = t.spikelet_length_cm;
  in.spikelet_width_cm = t.spikelet_width_cm;
  in.spikelet_angle_deg = t.spikelet_angle_deg;
  in.first_fruitlet_distance_cm = t.first_fruitlet_distance_cm;
  in.bundling_point_m = dds::to_eigen(t.bundling_point_m);
  in.camera_orientation = dds::to_eigen(t.camera_pose.orientation);
  in.quality_flags = t.quality_flags;
  return in;
}
}  // namespace

runtime::ConfigSchema config_schema() {
  return runtime::ConfigSchema()
      .string(
          "model_dir", "",
          "folder of model files (*.json headers with *.weights.bin beside); --models overrides")
      .boolean("allow_missing_models", false,
               "start even when the folder is missing, holds no model or holds bad files (they are "
               "skipped and "
               "logged; tasks without a model are rejected)")
      .integer("reject_quality_flags", 31,
               "QUALITY_* bits of TaskParameters that make the mapper refuse a task (the axis and "
               "FD bits "
               "refuse by their own rules, docs/meta-mapper.md)",
               0, 127)
      .number("domain_margin", 0.0,
              "in_domain widens each training input range by this share of it", 0.0, 1.0)
      .number("throw_duration_s", 5.0, "duration tau of every throw", 0.1, 60.0)
      .integer("revision_memory", 100000, "task ids whose newest revision is remembered", 16,
               10000000);
}

MapperSettings mapper_settings(const runtime::Config& config) {
  MapperSettings s;
  s.mapping.reject_quality_flags =
      static_cast<std::uint32_t>(config.integer("reject_quality_flags"));
  s.mapping.domain_margin = static_cast<float>(config.number("domain_margin"));
  s.mapping.throw_duration_s = config.number("throw_duration_s");
  s.revision_memory = static_cast<std::size_t>(config.integer("revision_memory"));
  return s;
}

MapperLogic::MapperLogic(ModelRegistry models, const MapperSettings& settings)
    : models_(std::move(models)),
      settings_(settings.mapping),
      thinning_tasks_(settings.revision_memory),
      throwing_tasks_(settings.revision_memory) {}

bool MapperLogic::admit(runtime::TaskBook<>& tasks, const char* topic, std::uint64_t task_id,
                        std::uint32_t revision, MapperEvents& events) {
  if (auto reserved = dds::reserved_id_refusal(topic, task_id, runtime::Stage::mapper)) {
    events.rejections.push_back(std::move(*reserved));  // no outcome either: 0 names no task
    return false;
  }
  const std::optional<std::uint32_t> newest = tasks.newest(task_id);
  const runtime::RevisionVerdict verdict = tasks.offer(task_id, revision);
  if (runtime::accepted(verdict)) return true;
  // Ignored, never answered with an outcome: the newer revision is the one in flight.
  if (const auto refused =
          runtime::revision_refusal(runtime::Stage::mapper, verdict, task_id, revision, newest))
    events.rejections.emplace_back(topic, *refused);
  return false;
}

void MapperLogic::refuse(const char* topic, std::uint64_t task_id, std::uint32_t revision,
                         datethin_TaskKind kind, std::uint64_t bunch_id,
                         std::int64_t capture_time_ns, const runtime::Refusal& refusal,
                         MapperEvents& events) {
  const std::string& reason = refusal.reason();
  const datethin_TaskOutcome o = dds::task_outcome({.task_id = task_id,
                                                    .revision = revision,
                                                    .kind = kind,
                                                    .status = datethin_STATUS_REJECTED,
                                                    .stage = datethin_STAGE_MAPPER,
                                                    .reason = reason,
                                                    .bunch_id = bunch_id,
                                                    .capture_time_ns = capture_time_ns});
  events.rejections.emplace_back(
      topic,
      refusal.with_reason("task " + std::to_string(task_id) + " revision " +
                          std::to_string(revision) + ": " + reason),
      o);
}

MapperEvents MapperLogic::on_task(const datethin_TaskParameters& t) {
  MapperEvents events;
  if (!admit(thinning_tasks_, "TaskParameters", t.task_id, t.revision, events)) return events;
  const auto refuse_task = [&](const runtime::Refusal& refusal) {
    // An unknown kind from the wire is not loaded as the enum type: the outcome says thinning.
    const datethin_TaskKind kind = dds::enum_in_range(t.kind) ? t.kind : datethin_TASK_THINNING;
    refuse("TaskParameters", t.task_id, t.revision, kind, t.bunch_id, t.capture_time_ns, refusal,
           events);
    return events;
  };
  runtime::Validator v(runtime::Stage::mapper);
  dds::known_enum(v, "kind", t.kind, "a TaskKind");
  dds::known_enum(v, "whorl", t.whorl, "a Whorl");
  dds::known_enum(v, "epoch", t.epoch, "an Epoch");
  if (!v.ok()) return refuse_task(*v.refusal());
  if (dds::enum_raw(t.kind) != datethin_TASK_THINNING) {
    return refuse_task(
        refused_input("TaskParameters of kind TASK_THROWING: throws come as ThrowRequest"));
  }
  if (const auto bad = dds::find_non_finite(t))
    return refuse_task(refused_input(*bad + " is not finite"));
  if (!v.positive("range_m", t.range_m).ok()) return refuse_task(*v.refusal());
  const auto mapped = map_thinning(thinning_input(t), models_, settings_);
  if (!mapped) return refuse_task(mapped.refusal());
  events.meta.push_back(meta_of_thinning(t, *mapped, events));
  return events;
}

datethin_MetaParameters MapperLogic::meta_of_thinning(const datethin_TaskParameters& t,
                                                      const ThinningResult& r,
                                                      MapperEvents& events) {
  datethin_MetaParameters m =
      meta_of("task parameters", t.task_id, t.revision, datethin_TASK_THINNING, r, events);
  m.bunch_id = t.bunch_id;
  m.remaining_length_cm = r.remaining_length_cm;
  m.fixed_length_cm = r.fixed_length_cm;
  m.bundling_point_m = t.bundling_point_m;
  m.cut_direction = dds::to_idl(r.cut_direction);
  m.goal_m = dds::to_idl(r.goal_m);
  m.capture_time_ns = t.capture_time_ns;
  return m;
}

MapperEvents MapperLogic::on_throw(const datethin_ThrowRequest& t) {
  MapperEvents events;
  if (!admit(throwing_tasks_, "ThrowRequest", t.task_id, t.revision, events)) return events;
  const auto refuse_throw = [&](const runtime::Refusal& refusal) {
    refuse("ThrowRequest", t.task_id, t.revision, datethin_TASK_THROWING, 0, 0, refusal, events);
    return events;
  };
  runtime::Validator v(runtime::Stage::mapper);
  if (!dds::known_enum(v, "flight_model", t.flight_model, "a FlightModel").ok())
    return refuse_throw(*v.refusal());
  if (const auto bad = dds::find_non_finite(t))
    return refuse_throw(refused_input(*bad + " is not finite"));
  const auto mapped = map_throwing({t.landing_radius_m, t.landing_angle_deg}, models_, settings_);
  if (!mapped) return refuse_throw(mapped.refusal());
  const ThrowingResult& r = *mapped;
  datethin_MetaParameters m =
      meta_of("throw request", t.task_id, t.revision, datethin_TASK_THROWING, r, events);
  m.throw_angle_deg = r.throw_angle_deg;
  m.throw_height_m = r.throw_height_m;
  m.throw_radius_m = r.throw_radius_m;
  m.duration_s = r.duration_s;
  m.flight_model = t.flight_model;
  events.meta.push_back(m);
  return events;
}

MapperEvents MapperLogic::on_outcome(const datethin_TaskOutcome& o) {
  MapperEvents events;
  // Raw value: an out-of-range kind from the wire must not be loaded as the enum type.
  if (dds::enum_raw(o.kind) == datethin_TASK_THROWING) {
    throwing_tasks_.end(o.task_id);
  } else {
    thinning_tasks_.end(o.task_id);
  }
  // Retired so the writer's and the readers' instances (transient-local, keep-last 1) stay bounded.
  if (published_.erase(o.task_id) != 0) events.retired.push_back(o.task_id);
  return events;
}

}  // namespace datethin::mapper
