#pragma once
// Library objects (bunch, camera, sonar reading) -> contract samples. The samples' sequences
// borrow memory from the holder objects here, so a holder must outlive the write.

#include "sway.hpp"

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/sonar.hpp"

#include "datethin.h"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace datethin::generator {

[[nodiscard]] datethin_Pose to_pose(const Eigen::Isometry3d& pose);
[[nodiscard]] Eigen::Isometry3d from_pose(const datethin_Pose& pose);  // quaternion normalised
[[nodiscard]] datethin_Vector3 to_vector(const Eigen::Vector3d& v);
[[nodiscard]] datethin_Whorl to_idl(bunch::Whorl whorl);
[[nodiscard]] datethin_Epoch to_idl(bunch::Epoch epoch);

// Table 2 parameters as BunchTruth.drawn_parameters (p1..p18 in Table 2 units). p8 and p9 are
// triples that are the same for every bunch; one number stands for each: p8 the middle cluster's
// offset fraction, p9 the bottom cluster's share (the one that defines L). The CSV has all three.
[[nodiscard]] std::array<double, datethin_BUNCH_PARAMETER_COUNT> drawn_parameters(
    const bunch::BunchParameters& p);

// BunchTruth with its spikelet and fruitlet sequences; geometry in the base frame at the rest pose.
class TruthSample {
 public:
  // Throws std::length_error when the bunch exceeds the contract's sequence bounds.
  // L, FD and the target are axial along the reference axis seen by `camera` at the rest pose
  // (the platform camera the rest pose is placed for; DESIGN 4.0).
  TruthSample(std::uint64_t bunch_id, const bunch::Bunch& bunch,
              const Eigen::Isometry3d& rest_base_T_bunch, const SwayMotion& sway,
              const bunch::PinholeCamera& camera);
  TruthSample(const TruthSample&) = delete;
  TruthSample& operator=(const TruthSample&) = delete;
  datethin_BunchTruth& sample() { return sample_; }

 private:
  datethin_BunchTruth sample_{};
  std::vector<datethin_Spikelet> spikelets_;
  std::vector<std::vector<datethin_Fruitlet>> fruitlets_;
};

struct CaptureLabels {
  std::string camera_id;
  std::string sonar_id;
  std::string tree_label;
  std::string row_label;
};

// CameraFrame of a bgr8 image (pixels borrowed from `image`, which must be continuous CV_8UC3).
void fill_camera_frame(datethin_CameraFrame& frame, const cv::Mat& image,
                       const bunch::PinholeCamera& camera, std::uint64_t bunch_id,
                       std::uint64_t frame_sequence, const bunch::Bunch& bunch,
                       const CaptureLabels& labels);

void fill_sonar_reading(datethin_SonarReading& reading, const bunch::SonarReading& measured,
                        const Eigen::Isometry3d& base_T_sonar, double load_error_fraction,
                        std::uint64_t bunch_id, std::uint64_t frame_sequence,
                        const CaptureLabels& labels);

}  // namespace datethin::generator
