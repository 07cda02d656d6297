#include "mapper_node.hpp"

#include "datethin/runtime/log.hpp"

namespace datethin::mapper {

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

MapperNode::MapperNode(dds::ServiceNode& node, const runtime::Config& config, LoadedModels models)
    : node_(node),
      logic_(std::move(models.registry), mapper_settings(config)),
      meta_(node.create_writer<datethin_MetaParameters>()),
      outcome_writer_(node.create_writer<datethin_TaskOutcome>()) {
  node_.set_counter("models", logic_.models());
  // Scale-out: another mapper instance's partition is left to it.
  node_.subscribe<datethin_TaskParameters>([this](const auto& s) {
    if (node_.owns(s.data->task_id)) apply(logic_.on_task(*s.data));
  });
  node_.subscribe<datethin_ThrowRequest>([this](const auto& s) {
    if (node_.owns(s.data->task_id)) apply(logic_.on_throw(*s.data));
  });
  node_.subscribe<datethin_TaskOutcome>(
      [this](const auto& s) { apply(logic_.on_outcome(*s.data)); });
  if (!models.errors.empty()) node_.error(models.errors.front());
  node_.set_state(logic_.models() && models.errors.empty() ? datethin_SERVICE_RUNNING
                                                           : datethin_SERVICE_DEGRADED);
}

void MapperNode::apply(const MapperEvents& events) {
  for (const dds::InputRefusal& r : events.rejections) {
    node_.reject(r.input, r.refusal);
    if (r.outcome) {
      datethin_TaskOutcome out = *r.outcome;
      node_.publish(outcome_writer_, out);
    }
  }
  for (const std::string& counter : events.counters) node_.add_to_counter(counter);
  for (const runtime::LogLine& line : events.log) runtime::write(node_.log(), line);
  for (const datethin_MetaParameters& m : events.meta) {
    datethin_MetaParameters out = m;
    if (node_.publish(meta_, out)) logic_.on_meta_written(m.task_id);
  }
  for (const std::uint64_t id : events.retired) {
    node_.retire(meta_, id, dds::QosLimits::kRetireGrace,
                 dds::ServiceNode::Retire::dispose_and_unregister);
  }
}

}  // namespace datethin::mapper
