#pragma once
// One synthetic date bunch: the values drawn from Table 2 and the geometry built from them.
//
// Bunch frame (all geometry in cm, as the thesis measures): origin at the bundling point, the
// centre of the bottom-cluster ring where the spikelets leave the rachis; z up (along the tree
// trunk, opposite to gravity); x and y horizontal. The untilted rachis axis is +z: the viewed
// rachis (elliptical cylinder) runs from z = 0 up to z = p3 toward the tree, the hidden rachis
// (cone) from z = 0 down to its apex at z = -p4 inside the spikelets. The rachis width p1 lies
// along y, its depth p2 along x. The tilt p5 rotates the rachis about +x (a rotation in the y-z
// plane), so with the default pose the tilt is seen in the camera's frontal plane; spikelet bases
// sit on the tilted cone and the spikelet shapes turn by half the tilt
// (GeometryRules::strand_tilt_share).
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datethin/bunch/parameter_table.hpp"
#include "datethin/bunch/random.hpp"

namespace datethin::bunch {

/// Number of points per spikelet curve (thesis 3.2.3).
inline constexpr int kSpikeletCurvePoints = 250;
/// Slots every 3 degrees around each cluster ring.
inline constexpr int kSlotsPerCluster = 120;

/// The values drawn for one bunch, once each (DESIGN 4.0). p13 and p16 are outcomes of the
/// generation and are filled from the built geometry.
struct BunchParameters {
  double p1_rachis_width_cm{};
  double p2_rachis_depth_cm{};
  double p3_viewed_rachis_length_cm{};
  double p4_hidden_rachis_length_cm{};
  double p5_rachis_tilt_deg{};
  int p6_spikelet_count{};  ///< drawn p6 rounded to the nearest whole spikelet: the bunch's target
  int p7_cluster_count{};
  std::array<double, kClusterCount> p8_cluster_offset_fraction{};
  std::array<double, kClusterCount> p9_cluster_share{};
  double p10_spikelet_length_cm{};
  double p11_spikelet_radius_cm{};
  double p12_clamp_width_cm{};
  double p13_fruitlets_per_bottom_spikelet{};  ///< outcome: mean attached fruitlets per bottom
                                               ///< spikelet
  double p14_first_fruitlet_distance_cm{};
  double p15_fruitlet_radius_cm{};
  double
      p16_mean_fruitlet_gap_cm{};  ///< outcome: mean gap between adjacent sites (rate 1.3 -> 0.77)
  double p17_fallout_probability{};
  double p18_bending{};
};

/// How p14, the first-fruitlet distance, is drawn (DESIGN 4.0).
enum class FirstFruitletReading {
  per_bunch,     ///< once per bunch, each spikelet within first_fruitlet_noise of it (the model)
  per_spikelet,  ///< thesis 3.2.3's per-curve wording: each spikelet draws its own p14 (sensitivity
                 ///< run)
};

/// Small per-spikelet and per-fruitlet variation around the bunch's values, and the geometric
/// choices the thesis leaves open. Defaults are the documented model (docs/bunch-model.md).
struct GeometryRules {
  FirstFruitletReading first_fruitlet{FirstFruitletReading::per_bunch};
  double spikelet_length_noise{0.03};       ///< relative sigma of each spikelet's length
  double first_fruitlet_noise{0.05};        ///< relative sigma of each spikelet's p14
  double fruitlet_radius_noise{0.05};       ///< relative sigma of each fruitlet's radius (uniform)
  double clamp_radius_noise{0.08};          ///< relative sigma of each tip's radial distance
  double slot_angle_noise_deg{0.8};         ///< sigma of a spikelet's angle around its slot
  double typical_share{0.7};                ///< Bern(0.7) of spikelets keep the typical curvature
  double typical_control_noise_cm{1.5};     ///< white noise on control points, typical spikelets
  double disordered_control_noise_cm{7.0};  ///< larger noise for the remaining spikelets
  std::array<double, kClusterCount> tip_radius_share{1.0, 0.7, 0.45};  ///< tip radius / (p12 / 2)
  double strand_radius_cm{0.3};       ///< drawn thickness of a spikelet strand
  double spiral_pitch_cm{3.0};        ///< arc length per turn of the fruitlet spiral
  double min_spiral_radius_cm{0.35};  ///< fruitlet centres stay off the strand axis
  double strand_tilt_share{0.5};      ///< spikelet shapes follow this share of the p5 tilt
};

struct Fruitlet {
  Eigen::Vector3d center_cm{Eigen::Vector3d::Zero()};
  double radius_cm{};
  double arc_cm{};  ///< arc length from the spikelet base to the fruitlet's site
};

struct Spikelet {
  Cluster cluster{Cluster::bottom};
  int slot{};                                   ///< 0..119 around the cluster ring
  double angle_rad{};                           ///< angle around the rachis, slot angle plus noise
  bool typical{true};                           ///< typical curvature (true) or disordered (false)
  std::array<Eigen::Vector3d, 4> control_cm{};  ///< V0..V3 of thesis eq. 7, after scaling
  std::vector<Eigen::Vector3d> curve_cm;        ///< kSpikeletCurvePoints points, V0 first
  double length_cm{};                           ///< arc length of the 250-point polyline
  double first_fruitlet_distance_cm{};          ///< this spikelet's p14
  std::vector<double> site_arc_cm;              ///< every fruitlet site before fallout
  std::vector<Fruitlet> fruitlets;              ///< the sites that kept their fruitlet
};

struct Rachis {
  double width_cm{};          ///< p1, along y before tilt
  double depth_cm{};          ///< p2, along x before tilt
  double viewed_length_cm{};  ///< p3, cylinder from the bundling point toward the tree
  double hidden_length_cm{};  ///< p4, cone from the bundling point to its apex
  Eigen::Matrix3d rotation{Eigen::Matrix3d::Identity()};  ///< bunch_R_rachis: the p5 tilt
  [[nodiscard]] Eigen::Vector3d axis() const { return rotation.col(2); }  ///< toward the tree
};

struct Bunch {
  std::uint64_t seed{};
  Whorl whorl{Whorl::first};
  Epoch epoch{Epoch::first};
  BunchParameters parameters;
  Rachis rachis;
  std::vector<Spikelet> spikelets;  ///< bottom cluster first, then middle, then top
  std::array<int, kClusterCount> spikelets_per_cluster{};
};

/// Draws one value of every Table 2 parameter (p13 and p16 left for the geometry to fill).
[[nodiscard]] BunchParameters draw_parameters(const ParameterSet& set, Engine& engine);

/// Builds the bunch from an engine the caller owns. Consumes a fixed sequence per outcome, so the
/// same engine state gives the same bunch.
[[nodiscard]] Bunch generate_bunch(Whorl whorl, Epoch epoch, Engine& engine,
                                   const GeometryRules& rules = {});
/// Convenience: a fresh Engine seeded with `seed`; the result records the seed.
[[nodiscard]] Bunch generate_bunch(Whorl whorl, Epoch epoch, std::uint64_t seed,
                                   const GeometryRules& rules = {});
/// The same into an existing bunch, reusing its buffers (no allocation once warm): for loops that
/// make many bunches. The result is identical to the returning overloads.
void generate_bunch(Whorl whorl, Epoch epoch, Engine& engine, Bunch& out,
                    const GeometryRules& rules = {});
void generate_bunch(Whorl whorl, Epoch epoch, std::uint64_t seed, Bunch& out,
                    const GeometryRules& rules = {});

/// Cubic Bezier (thesis eq. 7) sampled at `points` values of t evenly spaced in [0, 1].
[[nodiscard]] std::vector<Eigen::Vector3d> bezier_points(
    const std::array<Eigen::Vector3d, 4>& control, int points);

/// Exact binary image of the bunch (little-endian IEEE doubles): the determinism contract.
[[nodiscard]] std::vector<std::uint8_t> serialize(const Bunch& bunch);

/// Total attached fruitlets (also the ground-truth fruitlet load).
[[nodiscard]] int count_fruitlets(const Bunch& bunch);

}  // namespace datethin::bunch
