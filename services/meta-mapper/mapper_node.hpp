#pragma once
// The meta-mapper service: TaskParameters (thinning) and ThrowRequest (throwing) in, MetaParameters
// out, TaskOutcome REJECTED for every refusal. A thin node: conversion to and from the pure types
// of mapping.hpp, the revision filter, and instance disposal once a task's outcome is seen.

#include "mapping.hpp"

#include "datethin/dds/node.hpp"
#include "datethin/runtime/config.hpp"
#include "datethin/runtime/task_book.hpp"

#include <cstdint>
#include <set>
#include <string>

namespace datethin::mapper {

// The config keys of the service (see docs/meta-mapper.md).
[[nodiscard]] runtime::ConfigSchema config_schema();

struct LoadedModels {
  ModelRegistry registry;
  std::vector<std::string> errors;  // bad files etc., tolerated only with allow_missing_models
};

// Loads the model directory (`--models` wins over the config's model_dir) and applies the
// allow_missing_models rule. Throws std::runtime_error naming every bad file when it must refuse.
[[nodiscard]] LoadedModels load_models(const std::string& models_option,
                                       const runtime::Config& config, spdlog::logger& log);

class MapperNode {
 public:
  // SERVICE_DEGRADED (with the first load error as last_error) when models are missing or bad.
  MapperNode(dds::ServiceNode& node, const runtime::Config& config, LoadedModels models);

 private:
  void on_task(const datethin_TaskParameters& t);
  void on_throw(const datethin_ThrowRequest& t);
  void on_outcome(const datethin_TaskOutcome& o);
  // False (and counted) when the revision is stale or the task already ended.
  bool admit(runtime::TaskBook<>& tasks, const char* topic, std::uint64_t task_id,
             std::uint32_t revision);
  void refuse(const char* topic, std::uint64_t task_id, std::uint32_t revision,
              datethin_TaskKind kind, std::uint64_t bunch_id, std::int64_t capture_time_ns,
              const runtime::Refusal& refusal);

  dds::ServiceNode& node_;
  ModelRegistry models_;
  Settings settings_;
  runtime::TaskBook<> thinning_tasks_;
  runtime::TaskBook<> throwing_tasks_;
  std::set<std::uint64_t> published_;  // task ids with a live MetaParameters instance
  const dds::Writer<datethin_MetaParameters>& meta_;
  const dds::Writer<datethin_TaskOutcome>& outcome_writer_;
};

}  // namespace datethin::mapper
