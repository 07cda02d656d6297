#pragma once
// meta-mapper's logic without DDS entities: which TaskParameters and ThrowRequest revisions are
// mapped (runtime::TaskBook per task kind), the checks before the mapping, the mapping itself
// (mapping.hpp), the REJECTED outcome of every refusal, and the end of a task. Every call says
// what the node is to do (MapperEvents); MapperNode wires it to topics.

#include "mapping.hpp"

#include "datethin.h"
#include "datethin/dds/input_refusal.hpp"
#include "datethin/runtime/config.hpp"
#include "datethin/runtime/log.hpp"
#include "datethin/runtime/task_book.hpp"

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace datethin::mapper {

// The config keys of the service (see docs/meta-mapper.md).
[[nodiscard]] runtime::ConfigSchema config_schema();

// What the logic takes of the config (the model folder and allow_missing_models are the node's).
struct MapperSettings {
  Settings mapping;
  std::size_t revision_memory = 100000;
};
[[nodiscard]] MapperSettings mapper_settings(const runtime::Config& config);

// What one call asks the node to do, in this order: refuse `rejections` (publishing the REJECTED
// outcome each carries), count `counters` once each, log `log`, publish `meta` (and tell the logic
// which were written: on_meta_written), retire the MetaParameters instances of `retired`.
struct MapperEvents {
  std::vector<dds::InputRefusal> rejections;
  std::vector<std::string> counters;
  std::vector<runtime::LogLine> log;
  std::vector<datethin_MetaParameters> meta;
  std::vector<std::uint64_t> retired;
};

class MapperLogic {
 public:
  MapperLogic(ModelRegistry models, const MapperSettings& settings);

  MapperEvents on_task(const datethin_TaskParameters& t);
  MapperEvents on_throw(const datethin_ThrowRequest& t);
  // The task is over: later revisions are not mapped, and its MetaParameters instance is retired.
  MapperEvents on_outcome(const datethin_TaskOutcome& o);
  // The node wrote the MetaParameters of `task_id`: its instance is live until the task's outcome.
  void on_meta_written(std::uint64_t task_id) { published_.insert(task_id); }

  [[nodiscard]] std::size_t models() const { return models_.size(); }

 private:
  // False (with the refusal in `events`) when the revision is stale, repeated or of an ended task.
  bool admit(runtime::TaskBook<>& tasks, const char* topic, std::uint64_t task_id,
             std::uint32_t revision, MapperEvents& events);
  // The refusal of a task's revision: refused input and a REJECTED outcome at the mapper's stage.
  static void refuse(const char* topic, std::uint64_t task_id, std::uint32_t revision,
                     datethin_TaskKind kind, std::uint64_t bunch_id, std::int64_t capture_time_ns,
                     const runtime::Refusal& refusal, MapperEvents& events);
  // The MetaParameters of a mapped TaskParameters.
  static datethin_MetaParameters meta_of_thinning(const datethin_TaskParameters& t,
                                                  const ThinningResult& r, MapperEvents& events);

  ModelRegistry models_;
  Settings settings_;
  runtime::TaskBook<> thinning_tasks_;
  runtime::TaskBook<> throwing_tasks_;
  std::set<std::uint64_t> published_;  // task ids with a live MetaParameters instance
};

}  // namespace datethin::mapper
