#pragma once
// The meta-mapper service: TaskParameters (thinning) and ThrowRequest (throwing) in, MetaParameters
// out, TaskOutcome REJECTED for every refusal. Only the DDS wiring and the model folder: the
// decisions are MapperLogic's (mapper_logic.hpp), the mapping mapping.hpp's.

#include "mapper_logic.hpp"

#include "datethin/dds/node.hpp"
#include "datethin/runtime/config.hpp"

#include <string>
#include <vector>

namespace datethin::mapper {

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
  void apply(const MapperEvents& events);

  dds::ServiceNode& node_;
  MapperLogic logic_;
  const dds::Writer<datethin_MetaParameters>& meta_;
  const dds::Writer<datethin_TaskOutcome>& outcome_writer_;
};

}  // namespace datethin::mapper
