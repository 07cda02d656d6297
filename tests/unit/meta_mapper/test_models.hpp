#pragma once
// Models with a known mapping for the meta-mapper's unit tests (mapping_test.cpp,
// mapper_logic_test.cpp), built in memory: no files, no training.
#include "mapping.hpp"

#include <Eigen/Geometry>

#include <string>
#include <utility>

namespace datethin::mapper::test_models {

namespace dl = datethin::learning;

// A camera looking along base +x from behind the bunch: image right = base -y, image down = base
// -z.
inline Eigen::Quaterniond camera_facing_plus_x() {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);  // camera x (right) in the base frame
  r.col(1) = Eigen::Vector3d(0, 0, -1);  // camera y (down)
  r.col(2) = Eigen::Vector3d(1, 0, 0);   // camera z (forward)
  return Eigen::Quaterniond(r);
}

// A thinning model with a known mapping: L = FL / 2 cm (one hidden ReLU unit passing FL through),
// trained ranges FL 0..100, LS 0..100, WS 0..50, AS -90..90.
inline dl::Model half_fruitlet_load_model(int whorl = 1, int epoch = 1) {
  dl::MlpRegressor r;
  r.input_scaler.min = Eigen::RowVectorXf(4);
  r.input_scaler.min << 0, 0, 0, -90;
  r.input_scaler.max = Eigen::RowVectorXf(4);
  r.input_scaler.max << 100, 100, 50, 90;
  r.output_scaler.min = Eigen::RowVectorXf::Constant(1, 0.0F);
  r.output_scaler.max = Eigen::RowVectorXf::Constant(1, 50.0F);
  const dl::MlpArchitecture a{4, 1, 1, 1};
  // Layer 1: weights (1 x 4) then bias; layer 2: weight (1 x 1) then bias.
  r.network = dl::Mlp(a, dl::AlignedFloats{1, 0, 0, 0, 0, 1, 0});
  dl::ModelHeader h;
  h.task = "thinning";
  h.whorl = whorl;
  h.epoch = epoch;
  h.inputs = {{"FL", "count"}, {"LS", "cm"}, {"WS", "cm"}, {"AS", "deg"}};
  h.outputs = {{"L", "cm"}};
  h.command = "unit test";
  h.training.samples = 10;
  h.training.output_mean = Eigen::RowVectorXf::Constant(1, 25.0F);
  for (const auto& n : {"FL", "LS", "WS", "AS", "L"}) h.training.columns.push_back({n, 0, 1, 0, 1});
  return dl::Model(h, r);
}

inline ModelRegistry registry_with(dl::Model m, const std::string& id = "thinning_w1_e1.json") {
  ModelRegistry reg;
  reg.add(prepare_model(std::move(m), id));
  return reg;
}

}  // namespace datethin::mapper::test_models
