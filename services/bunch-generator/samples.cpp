#include "samples.hpp"

#include "datethin/bunch/ground_truth.hpp"
#include "datethin/bunch/parameter_table.hpp"
#include "datethin/dds/sample.hpp"

#include <stdexcept>

namespace datethin::generator {

datethin_Vector3 to_vector(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

datethin_Pose to_pose(const Eigen::Isometry3d& pose) {
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  // One of the two equal quaternions, w >= 0, so equal poses give equal bytes.
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  datethin_Pose out{};
  out.position_m = to_vector(pose.translation());
  out.orientation = {q.w(), q.x(), q.y(), q.z()};
  return out;
}

Eigen::Isometry3d from_pose(const datethin_Pose& pose) {
  Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y,
                       pose.orientation.z);
  q.normalize();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = q.toRotationMatrix();
  out.translation() = Eigen::Vector3d(pose.position_m.x, pose.position_m.y, pose.position_m.z);
  return out;
}

// The IDL numbers whorls and epochs as the parameter table does: 1 to 3 (0: unknown).
static_assert(static_cast<int>(datethin_WHORL_1) == static_cast<int>(bunch::Whorl::first) &&
              static_cast<int>(datethin_WHORL_3) == static_cast<int>(bunch::Whorl::third));
static_assert(static_cast<int>(datethin_EPOCH_1) == static_cast<int>(bunch::Epoch::first) &&
              static_cast<int>(datethin_EPOCH_3) == static_cast<int>(bunch::Epoch::third));

datethin_Whorl to_idl(bunch::Whorl whorl) {
  return static_cast<datethin_Whorl>(static_cast<int>(whorl));
}

datethin_Epoch to_idl(bunch::Epoch epoch) {
  return static_cast<datethin_Epoch>(static_cast<int>(epoch));
}

std::array<double, datethin_BUNCH_PARAMETER_COUNT> drawn_parameters(
    const bunch::BunchParameters& p) {
  return {p.p1_rachis_width_cm,
          p.p2_rachis_depth_cm,
          p.p3_viewed_rachis_length_cm,
          p.p4_hidden_rachis_length_cm,
          p.p5_rachis_tilt_deg,
          static_cast<double>(p.p6_spikelet_count),
          static_cast<double>(p.p7_cluster_count),
          p.p8_cluster_offset_fraction[static_cast<std::size_t>(bunch::Cluster::middle)],
          p.p9_cluster_share[static_cast<std::size_t>(bunch::Cluster::bottom)],
          p.p10_spikelet_length_cm,
          p.p11_spikelet_radius_cm,
          p.p12_clamp_width_cm,
          p.p13_fruitlets_per_bottom_spikelet,
          p.p14_first_fruitlet_distance_cm,
          p.p15_fruitlet_radius_cm,
          p.p16_mean_fruitlet_gap_cm,
          p.p17_fallout_probability,
          p.p18_bending};
}

TruthSample::TruthSample(std::uint64_t bunch_id, const bunch::Bunch& bunch,
                         const Eigen::Isometry3d& rest_base_T_bunch, const SwayMotion& sway,
                         const bunch::PinholeCamera& camera) {
  if (bunch.spikelets.size() > datethin_MAX_SPIKELETS) {
    throw std::length_error("bunch has " + std::to_string(bunch.spikelets.size()) +
                            " spikelets, the contract allows " +
                            std::to_string(datethin_MAX_SPIKELETS));
  }
  sample_.bunch_id = bunch_id;
  sample_.seed = bunch.seed;
  sample_.whorl = to_idl(bunch.whorl);
  sample_.epoch = to_idl(bunch.epoch);
  const auto drawn = drawn_parameters(bunch.parameters);
  std::copy(drawn.begin(), drawn.end(), sample_.drawn_parameters);
  sample_.fruitlet_load = static_cast<std::uint32_t>(bunch::fruitlet_load(bunch));
  const bunch::AxialTruth axial = bunch::axial_truth(bunch, rest_base_T_bunch, camera);
  sample_.remaining_length_cm = axial.remaining_length_cm;
  sample_.target_fruitlets_per_spikelet = static_cast<std::uint32_t>(
      bunch::table2(bunch.whorl, bunch.epoch).kept_fruitlets_per_bottom_spikelet);
  sample_.target_fruits_left = static_cast<std::uint32_t>(axial.target_fruits_left);
  sample_.bundling_point_m = to_vector(bunch::bundling_point_base_m(bunch, rest_base_T_bunch));
  sample_.bunch_pose = to_pose(rest_base_T_bunch);
  sample_.sway.pivot_m = to_vector(sway.pivot_m);
  sample_.sway.axis = to_vector(sway.axis);
  sample_.sway.amplitude_deg = sway.amplitude_deg;
  sample_.sway.period_s = sway.period_s;
  sample_.sway.phase_rad = sway.phase_rad;
  sample_.sway.start_time_ns = sway.start_time_ns;

  spikelets_.resize(bunch.spikelets.size());
  fruitlets_.resize(bunch.spikelets.size());
  for (std::size_t i = 0; i < bunch.spikelets.size(); ++i) {
    const auto& from = bunch.spikelets[i];
    if (from.fruitlets.size() > datethin_MAX_FRUITLETS_PER_SPIKELET) {
      throw std::length_error(
          "spikelet " + std::to_string(i) + " has " + std::to_string(from.fruitlets.size()) +
          " fruitlets, the contract allows " + std::to_string(datethin_MAX_FRUITLETS_PER_SPIKELET));
    }
    auto& to = spikelets_[i];
    to.cluster = static_cast<std::uint8_t>(from.cluster);
    for (std::size_t k = 0; k < 4; ++k) {
      to.bezier_control_points_m[k] =
          to_vector(bunch::to_base_m(rest_base_T_bunch, from.control_cm[k]));
    }
    to.length_m = 0.01 * from.length_cm;
    auto& fruit = fruitlets_[i];
    fruit.reserve(from.fruitlets.size());
    for (const auto& f : from.fruitlets) {
      fruit.push_back(
          {to_vector(bunch::to_base_m(rest_base_T_bunch, f.center_cm)), 0.01 * f.radius_cm});
    }
    dds::borrow(to.fruitlets, fruit.data(), fruit.size());
  }
  dds::borrow(sample_.spikelets, spikelets_.data(), spikelets_.size());
}

void fill_camera_frame(datethin_CameraFrame& frame, const cv::Mat& image,
                       const bunch::PinholeCamera& camera, std::uint64_t bunch_id,
                       std::uint64_t frame_sequence, const bunch::Bunch& bunch,
                       const CaptureLabels& labels) {
  if (image.type() != CV_8UC3 || !image.isContinuous())
    throw std::logic_error("camera frame must be continuous bgr8");
  dds::set_string(frame.camera_id, labels.camera_id);
  frame.frame_sequence = frame_sequence;
  frame.bunch_id = bunch_id;
  frame.context.whorl = to_idl(bunch.whorl);
  frame.context.epoch = to_idl(bunch.epoch);
  dds::set_string(frame.context.tree_label, labels.tree_label);
  dds::set_string(frame.context.row_label, labels.row_label);
  frame.width_px = static_cast<std::uint32_t>(image.cols);
  frame.height_px = static_cast<std::uint32_t>(image.rows);
  frame.encoding = datethin_ENCODING_BGR8;
  frame.intrinsics.fx_px = camera.fx_px;
  frame.intrinsics.fy_px = camera.fy_px;
  frame.intrinsics.cx_px = camera.cx_px;
  frame.intrinsics.cy_px = camera.cy_px;
  for (double& d : frame.intrinsics.distortion) d = 0.0;  // synthetic pinhole: no distortion
  frame.camera_pose = to_pose(camera.base_T_camera);
  dds::borrow(frame.pixels, const_cast<std::uint8_t*>(image.ptr<std::uint8_t>()),
              image.total() * image.elemSize());
}

void fill_sonar_reading(datethin_SonarReading& reading, const bunch::SonarReading& measured,
                        const Eigen::Isometry3d& base_T_sonar, double load_error_fraction,
                        std::uint64_t bunch_id, std::uint64_t frame_sequence,
                        const CaptureLabels& labels) {
  dds::set_string(reading.sensor_id, labels.sonar_id);
  reading.bunch_id = bunch_id;
  reading.frame_sequence = frame_sequence;
  reading.range_m = measured.range_m;
  reading.fruitlet_load_estimate = measured.fruitlet_load_estimate;
  reading.fruitlet_load_error_fraction = load_error_fraction;
  reading.sensor_pose = to_pose(base_T_sonar);
}

}  // namespace datethin::generator
