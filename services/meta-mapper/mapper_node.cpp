#include "mapper_node.hpp"

#include "datethin/dds/checks.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/runtime/log.hpp"

namespace datethin::mapper {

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

LoadedModels load_models(const std::string& models_option, const runtime::Config& config,
                         spdlog::logger& log) {
  const std::string dir = models_option.empty() ? config.string("model_dir") : models_option;
  const bool allow_missing = config.boolean("allow_missing_models");
  ModelRegistry models;
  std::vector<std::string> errors;
  if (dir.empty()) {
    errors.emplace_back("no model directory (give --models DIR or model_dir in the config)");
  } else {
    auto report = models.load_directory(dir);
    errors = std::move(report.errors);
    for (const auto& id : report.loaded)
      log.info("\"model loaded\" model_id={}", runtime::quoted(id));
    if (models.size() == 0 && errors.empty()) errors.push_back(dir + ": no model files (*.json)");
  }
  for (const auto& e : errors) log.error("\"model not usable\" reason={}", runtime::quoted(e));
  if (!errors.empty() && !allow_missing) {
    std::string all;
    for (const auto& e : errors) all += (all.empty() ? "" : "; ") + e;
    throw std::runtime_error("refusing to start (set allow_missing_models to run anyway): " + all);
  }
  return {std::move(models), std::move(errors)};
}

namespace {
runtime::Refusal invalid_task(std::string reason) {
  return {runtime::Stage::mapper, runtime::RefusalCode::invalid_input, std::move(reason)};
}
Eigen::Vector3d vec(const datethin_Vector3& v) {
  return {v.x, v.y, v.z};
}
datethin_Vector3 vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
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
template <class Result>
dds::Owned<datethin_MetaParameters> meta_of(dds::ServiceNode& node, const char* what,
                                            std::uint64_t task_id, std::uint32_t revision,
                                            datethin_TaskKind kind, const Result& r) {
  if (!r.in_domain) {
    node.add_to_counter("out_of_domain");
    node.log().warn("\"{} outside the training ranges\" task_id={} inputs={} model_id={}", what,
                    task_id, join(r.out_of_domain), r.model_id);
  }
  dds::Owned<datethin_MetaParameters> m;
  m->task_id = task_id;
  m->revision = revision;
  m->kind = kind;
  dds::set_string(m->model_id, r.model_id);
  m->in_domain = r.in_domain;
  return m;
}
}  // namespace

MapperNode::MapperNode(dds::ServiceNode& node, const runtime::Config& config, LoadedModels models)
    : node_(node),
      models_(std::move(models.registry)),
      thinning_tasks_(static_cast<std::size_t>(config.integer("revision_memory"))),
      throwing_tasks_(static_cast<std::size_t>(config.integer("revision_memory"))),
      meta_(node.create_writer<datethin_MetaParameters>()),
      outcome_writer_(node.create_writer<datethin_TaskOutcome>()) {
  settings_.reject_quality_flags =
      static_cast<std::uint32_t>(config.integer("reject_quality_flags"));
  settings_.domain_margin = static_cast<float>(config.number("domain_margin"));
  settings_.throw_duration_s = config.number("throw_duration_s");
  node_.set_counter("models", models_.size());
  node_.subscribe<datethin_TaskParameters>([this](const auto& s) { on_task(*s.data); });
  node_.subscribe<datethin_ThrowRequest>([this](const auto& s) { on_throw(*s.data); });
  node_.subscribe<datethin_TaskOutcome>([this](const auto& s) { on_outcome(*s.data); });
  if (!models.errors.empty()) node_.error(models.errors.front());
  node_.set_state(models_.size() && models.errors.empty() ? datethin_SERVICE_RUNNING
                                                          : datethin_SERVICE_DEGRADED);
}

bool MapperNode::admit(runtime::TaskBook<>& tasks, const char* topic, std::uint64_t task_id,
                       std::uint32_t revision) {
  if (runtime::is_reserved_task_id(task_id)) {
    // No outcome either: 0 names no task.
    node_.reject(topic, runtime::reserved_task_id_refusal(runtime::Stage::mapper));
    return false;
  }
  const std::optional<std::uint32_t> newest = tasks.newest(task_id);
  const runtime::RevisionVerdict verdict = tasks.offer(task_id, revision);
  if (runtime::accepted(verdict)) return true;
  // Ignored, never answered with an outcome: the newer revision is the one in flight.
  if (const auto refused =
          runtime::revision_refusal(runtime::Stage::mapper, verdict, task_id, revision, newest))
    node_.reject(topic, *refused);
  return false;
}

void MapperNode::refuse(const char* topic, std::uint64_t task_id, std::uint32_t revision,
                        datethin_TaskKind kind, std::uint64_t bunch_id,
                        std::int64_t capture_time_ns, const runtime::Refusal& refusal) {
  const std::string& reason = refusal.reason();
  node_.reject(topic, refusal.with_reason("task " + std::to_string(task_id) + " revision " +
                                          std::to_string(revision) + ": " + reason));
  dds::Owned<datethin_TaskOutcome> o;
  o->task_id = task_id;
  o->revision = revision;
  o->kind = kind;
  o->status = datethin_STATUS_REJECTED;
  o->stage = datethin_STAGE_MAPPER;
  dds::set_string(o->reason, reason);
  o->bunch_id = bunch_id;
  o->capture_time_ns = capture_time_ns;
  node_.publish(outcome_writer_, *o);
}

void MapperNode::on_task(const datethin_TaskParameters& t) {
  if (!node_.owns(t.task_id)) return;  // another mapper instance's partition
  if (!admit(thinning_tasks_, "TaskParameters", t.task_id, t.revision)) return;
  const auto refuse_task = [&](const runtime::Refusal& refusal) {
    // An unknown kind from the wire is not loaded as the enum type: the outcome says thinning.
    const datethin_TaskKind kind = dds::enum_in_range(t.kind) ? t.kind : datethin_TASK_THINNING;
    refuse("TaskParameters", t.task_id, t.revision, kind, t.bunch_id, t.capture_time_ns, refusal);
  };
  runtime::Validator v(runtime::Stage::mapper);
  dds::known_enum(v, "kind", t.kind, "a TaskKind");
  dds::known_enum(v, "whorl", t.whorl, "a Whorl");
  dds::known_enum(v, "epoch", t.epoch, "an Epoch");
  if (!v.ok()) return refuse_task(*v.refusal());
  if (dds::enum_raw(t.kind) != datethin_TASK_THINNING) {
    return refuse_task(
        invalid_task("TaskParameters of kind TASK_THROWING: throws come as ThrowRequest"));
  }
  if (const auto bad = dds::find_non_finite(t))
    return refuse_task(invalid_task(*bad + " is not finite"));
  if (!v.positive("range_m", t.range_m).ok()) return refuse_task(*v.refusal());

  ThinningInput in;
  in.whorl = whorl_number(t.whorl);
  in.epoch = epoch_number(t.epoch);
  in.fruitlet_load = t.fruitlet_load;
  in.spikelet_length_cm = t.spikelet_length_cm;
  in.spikelet_width_cm = t.spikelet_width_cm;
  in.spikelet_angle_deg = t.spikelet_angle_deg;
  in.first_fruitlet_distance_cm = t.first_fruitlet_distance_cm;
  in.bundling_point_m = vec(t.bundling_point_m);
  const auto& q = t.camera_pose.orientation;
  in.camera_orientation = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
  in.quality_flags = t.quality_flags;
  const auto mapped = map_thinning(in, models_, settings_);
  if (!mapped) return refuse_task(mapped.refusal());
  const ThinningResult& r = *mapped;
  auto m = meta_of(node_, "task parameters", t.task_id, t.revision, datethin_TASK_THINNING, r);
  m->bunch_id = t.bunch_id;
  m->remaining_length_cm = r.remaining_length_cm;
  m->fixed_length_cm = r.fixed_length_cm;
  m->bundling_point_m = t.bundling_point_m;
  m->cut_direction = vec(r.cut_direction);
  m->goal_m = vec(r.goal_m);
  m->capture_time_ns = t.capture_time_ns;
  if (node_.publish(meta_, *m)) published_.insert(t.task_id);
}

void MapperNode::on_throw(const datethin_ThrowRequest& t) {
  if (!node_.owns(t.task_id)) return;
  if (!admit(throwing_tasks_, "ThrowRequest", t.task_id, t.revision)) return;
  const auto refuse_throw = [&](const runtime::Refusal& refusal) {
    refuse("ThrowRequest", t.task_id, t.revision, datethin_TASK_THROWING, 0, 0, refusal);
  };
  runtime::Validator v(runtime::Stage::mapper);
  if (!dds::known_enum(v, "flight_model", t.flight_model, "a FlightModel").ok())
    return refuse_throw(*v.refusal());
  if (const auto bad = dds::find_non_finite(t))
    return refuse_throw(invalid_task(*bad + " is not finite"));
  const auto mapped = map_throwing({t.landing_radius_m, t.landing_angle_deg}, models_, settings_);
  if (!mapped) return refuse_throw(mapped.refusal());
  const ThrowingResult& r = *mapped;
  auto m = meta_of(node_, "throw request", t.task_id, t.revision, datethin_TASK_THROWING, r);
  m->throw_angle_deg = r.throw_angle_deg;
  m->throw_height_m = r.throw_height_m;
  m->throw_radius_m = r.throw_radius_m;
  m->duration_s = r.duration_s;
  m->flight_model = t.flight_model;
  if (node_.publish(meta_, *m)) published_.insert(t.task_id);
}

void MapperNode::on_outcome(const datethin_TaskOutcome& o) {
  // The task is over: later revisions are not mapped, and our MetaParameters instance is retired
  // so the writer's and the readers' instances (transient-local, keep-last 1) stay bounded.
  // Raw value: an out-of-range kind from the wire must not be loaded as the enum type.
  if (dds::enum_raw(o.kind) == datethin_TASK_THROWING) {
    throwing_tasks_.end(o.task_id);
  } else {
    thinning_tasks_.end(o.task_id);
  }
  if (published_.erase(o.task_id) != 0) {
    node_.retire(meta_, o.task_id, dds::QosLimits::kRetireGrace,
                 dds::ServiceNode::Retire::dispose_and_unregister);
  }
}

}  // namespace datethin::mapper
