#pragma once
// The meta-mapper's pure logic, without DDS: which model serves which task, the newest-revision
// filter, the checks on task parameters, and the thinning goal geometry. The node only converts
// samples to these types and back, so everything here is unit-tested directly.
//
// Goal geometry (docs/meta-mapper.md): AS is the angle of the spikelets' axis (from the bundling
// point to the silhouette's centroid) from the image's downward vertical, in (-90, 90] degrees,
// positive when the axis leans toward the image's left (sensor-fusion's convention). In the camera
// frame (x right, y down, z forward) the cut direction, from the bundling point into the hanging
// spikelets, is the image "down" direction turned by AS toward -x: d_cam = (-sin AS, cos AS, 0). It
// is rotated into the base frame with the camera pose of the frame AS was measured in, and the goal
// is bundling_point_m + (L_cm / 100) * d_base.

#include "datethin/learning/model_file.hpp"
#include "datethin/runtime/refusal.hpp"
#include "datethin/vision/quality.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace datethin::mapper {

// The QUALITY_* bits of TaskParameters, defined once by perception (datethin/vision/quality.hpp).
namespace quality = vision::quality;

// ---- Models --------------------------------------------------------------------------------

// Which model serves a task: thinning models per whorl and season epoch (1..3), throwing models
// with whorl = epoch = 0.
struct ModelKey {
  std::string task;
  int whorl = 0;
  int epoch = 0;
  friend auto operator<=>(const ModelKey&, const ModelKey&) = default;
  [[nodiscard]] std::string describe() const;
};

// The inputs each task provides and the outputs it reads, by column name (the names `train`
// uses). A model uses any of the task's inputs, in any order: the shipped thinning models use FL,
// LS, WS, AS (the thesis's mapping), retrained ones add FD.
inline const std::vector<std::string> kThinningInputs{"FL", "LS", "WS", "AS", "FD"};
inline const std::vector<std::string> kThinningOutputs{"L"};
inline const std::vector<std::string> kThrowingInputs{"r", "alpha"};
inline const std::vector<std::string> kThrowingOutputs{"beta", "h", "R"};

// The unit of a known task or meta parameter ("count", "cm", "deg", "m"); "1" for another name.
[[nodiscard]] std::string unit_for(const std::string& name);

// A loaded model with what the service needs to feed it: for each of the model's input columns
// the task input that feeds it (an index into kThinningInputs / kThrowingInputs), and for each
// task output the model's output column.
struct LoadedModel {
  ModelKey key;
  std::string model_id;  // the header's file name, e.g. "thinning_w1_e1.json"
  std::filesystem::path path;
  learning::Model model;
  std::vector<std::size_t> input_sources;    // model input column k -> task input
  std::vector<Eigen::Index> output_columns;  // task output j -> model output column
  double fixed_length_cm = 0;                // thinning: the training mean of L

  [[nodiscard]] bool uses_input(const std::string& name) const;
};

// Checks that `model` can serve its task (task name known, whorl/epoch set for thinning, each
// model input one the task provides, the task's outputs present) and returns it ready to use.
// Throws std::runtime_error whose message starts with the file's path.
[[nodiscard]] LoadedModel prepare_model(learning::Model model, const std::filesystem::path& path);

class ModelRegistry {
 public:
  struct LoadReport {
    std::vector<std::string> loaded;  // model ids
    std::vector<std::string> errors;  // one message per bad file, each naming the file
  };
  // Loads every *.json in `directory` (each a model header with its weights beside it). Bad files
  // and duplicate (task, whorl, epoch) keys go into `errors`; good models are kept either way, so
  // the caller decides whether an error is fatal. A missing directory is one error.
  LoadReport load_directory(const std::filesystem::path& directory);
  void add(LoadedModel model);  // throws std::runtime_error on a duplicate key

  [[nodiscard]] const LoadedModel* find(const ModelKey& key) const;
  [[nodiscard]] std::size_t size() const { return models_.size(); }
  [[nodiscard]] std::vector<ModelKey> keys() const;

 private:
  std::map<ModelKey, LoadedModel> models_;
};

// ---- Geometry ------------------------------------------------------------------------------

// Unit cut direction in the base frame for AS [deg] seen by a camera whose frame (x right, y down,
// z forward) has orientation `camera_orientation` in the base frame (see the file comment).
[[nodiscard]] Eigen::Vector3d cut_direction(double spikelet_angle_deg,
                                            const Eigen::Quaterniond& camera_orientation);
// bundling_point_m + remaining_length_cm / 100 * direction.
[[nodiscard]] Eigen::Vector3d thinning_goal(const Eigen::Vector3d& bundling_point_m,
                                            double remaining_length_cm,
                                            const Eigen::Vector3d& direction);

// ---- Mapping -------------------------------------------------------------------------------

struct Settings {
  std::uint32_t reject_quality_flags = 31;  // QUALITY_* bits that make any task untrusted; the axis
                                            // and FD bits have their own rules (map_thinning)
  float domain_margin = 0.0F;               // in_domain widens training ranges by this share
  double throw_duration_s = 5.0;            // tau of every throw (thesis 5.1.1)
  double quaternion_tolerance = 1e-3;       // | |q| - 1 | allowed before a pose is refused
};

// What the node read from TaskParameters (no DDS types here).
struct ThinningInput {
  int whorl = 0;  // 0 = unknown
  int epoch = 0;
  double fruitlet_load = 0;
  double spikelet_length_cm = 0;
  double spikelet_width_cm = 0;
  double spikelet_angle_deg = 0;
  double first_fruitlet_distance_cm = 0;
  Eigen::Vector3d bundling_point_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond camera_orientation{1, 0, 0, 0};  // w, x, y, z as read, not normalised
  std::uint32_t quality_flags = 0;
};

struct ThinningResult {
  std::string model_id;
  bool in_domain = false;
  std::vector<std::string> out_of_domain;  // input names outside the training ranges
  double remaining_length_cm = 0;
  double fixed_length_cm = 0;  // the model's training mean of L
  Eigen::Vector3d cut_direction = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
};

struct ThrowingInput {
  double landing_radius_m = 0;
  double landing_angle_deg = 0;
};

struct ThrowingResult {
  std::string model_id;
  bool in_domain = false;
  std::vector<std::string> out_of_domain;
  double throw_angle_deg = 0;
  double throw_height_m = 0;
  double throw_radius_m = 0;
  double duration_s = 0;
};

// Names the quality bits set in `flags` ("QUALITY_NO_SONAR|QUALITY_CUT_BY_BORDER").
[[nodiscard]] std::string describe_quality_flags(std::uint32_t flags);

// The result, or the refusal of the task (Stage::mapper).
[[nodiscard]] runtime::Result<ThinningResult> map_thinning(const ThinningInput& in,
                                                           const ModelRegistry& models,
                                                           const Settings& settings);
[[nodiscard]] runtime::Result<ThrowingResult> map_throwing(const ThrowingInput& in,
                                                           const ModelRegistry& models,
                                                           const Settings& settings);

}  // namespace datethin::mapper
