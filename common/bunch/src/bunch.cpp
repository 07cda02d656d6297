#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/trig.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace datethin::bunch {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kSlotStepDeg = 360.0 / kSlotsPerCluster;

Eigen::Vector3d radial(double angle_rad) {
  return {std::cos(angle_rad), std::sin(angle_rad), 0.0};
}

Eigen::Vector3d noise3(Engine& engine, double sigma_xy, double sigma_z) {
  const double x = clipped_normal(engine, sigma_xy);
  const double y = clipped_normal(engine, sigma_xy);
  const double z = clipped_normal(engine, sigma_z);
  return {x, y, z};
}

// Cumulative arc length at each polyline point (first entry 0), into a reused buffer.
void cumulative_arc(const std::vector<Eigen::Vector3d>& points, std::vector<double>& cumulative) {
  cumulative.assign(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i) {
    cumulative[i] = cumulative[i - 1] + (points[i] - points[i - 1]).norm();
  }
}

void bezier_into(const std::array<Eigen::Vector3d, 4>& control, int points,
                 std::vector<Eigen::Vector3d>& out) {
  out.resize(static_cast<std::size_t>(std::max(points, 0)));
  const double last = static_cast<double>(std::max(points - 1, 1));
  for (int i = 0; i < points; ++i) {
    const double t = i / last;
    const double s = 1.0 - t;
    // Bernstein form of eq. 7.
    const double b0 = s * s * s;
    const double b1 = 3.0 * s * s * t;
    const double b2 = 3.0 * s * t * t;
    const double b3 = t * t * t;
    out[static_cast<std::size_t>(i)] =
        b0 * control[0] + b1 * control[1] + b2 * control[2] + b3 * control[3];
  }
}

struct BuildContext {
  const ParameterSet& set;
  const BunchParameters& p;
  const GeometryRules& rules;
  Epoch epoch;
  Eigen::Matrix3d rachis_tilt;  // full p5 turn: carries the spikelet bases
  Eigen::Matrix3d strand_tilt;  // the share of p5 the spikelet shapes follow
};

// The four Bezier points of one spikelet before it is scaled to its length. The shapes follow
// thesis 3.2.3: in the 1st epoch the spikelets hang like a broom with the tip at half the clamp
// width; in the 2nd and 3rd epochs they first rise (V1 above V0, V2 at the eq. 9 height) and V2, V3
// lie 90 degrees apart around the rachis, which makes the drooping, fanned-out shape of heavier
// bunches.
std::array<Eigen::Vector3d, 4> control_points(const BuildContext& ctx, Cluster cluster,
                                              double angle_rad, double length_cm,
                                              double tip_radius_cm, bool typical,
                                              const Eigen::Vector3d& v0, Engine& engine) {
  const auto& p = ctx.p;
  const auto& rules = ctx.rules;
  const double offset_cm = p.p8_cluster_offset_fraction[static_cast<std::size_t>(cluster)] *
                           p.p4_hidden_rachis_length_cm;
  // Eq. 8 in this frame: a straight hanging spikelet reaches z = -(p10 + offset); bending p18 lifts
  // the tip by p18 * (p3 + p10).
  const double hang_level_cm = -(length_cm + offset_cm);
  const double tip_z_cm =
      hang_level_cm + p.p18_bending * (p.p3_viewed_rachis_length_cm + p.p10_spikelet_length_cm);
  const double sigma = rules.typical_control_noise_cm;
  const double sigma_big = rules.disordered_control_noise_cm;
  const double base_radius_cm = std::hypot(v0.x(), v0.y());

  std::array<Eigen::Vector3d, 4> v{v0, v0, v0, v0};
  if (ctx.epoch == Epoch::first) {
    const Eigen::Vector3d u = radial(angle_rad);
    v[1] = u * (base_radius_cm + 0.55 * tip_radius_cm) +
           Eigen::Vector3d(0, 0, v0.z() - length_cm / 3.0);
    v[2] = u * (0.9 * tip_radius_cm) + Eigen::Vector3d(0, 0, v0.z() - 2.0 * length_cm / 3.0);
    v[3] = u * tip_radius_cm + Eigen::Vector3d(0, 0, tip_z_cm);
    // Typical spikelets: small white noise everywhere; the rest: much larger noise on the heights
    // of V1 and V2 (natural disorder).
    const double sigma_z = typical ? sigma : sigma_big;
    v[1] += noise3(engine, sigma, sigma_z);
    v[2] += noise3(engine, sigma, sigma_z);
    v[3] += noise3(engine, sigma, sigma);
  } else {
    const double quarter = 0.25 * std::numbers::pi;
    v[1] = radial(angle_rad) * (base_radius_cm + 0.25 * tip_radius_cm) +
           Eigen::Vector3d(0, 0, v0.z() + 0.12 * length_cm);
    // Eq. 9: V2 sits at height p3 + p10 above the hanging level of a bottom spikelet.
    const double v2_z_cm =
        -p.p10_spikelet_length_cm + p.p3_viewed_rachis_length_cm + p.p10_spikelet_length_cm;
    v[2] = radial(angle_rad - quarter) * (0.85 * tip_radius_cm) + Eigen::Vector3d(0, 0, v2_z_cm);
    v[3] = radial(angle_rad + quarter) * tip_radius_cm + Eigen::Vector3d(0, 0, tip_z_cm);
    const double sigma_xy = typical ? sigma : sigma_big;
    v[1] += noise3(engine, sigma_xy, sigma);
    v[2] += noise3(engine, sigma_xy, sigma);
    v[3] += noise3(engine, sigma_xy, sigma);
  }
  return v;
}

// Fruitlet sites along the spikelet (DESIGN 4.0): the first at the first curve point past p14
// from the base, then exponential gaps with rate p16 per cm of arc; each site
// loses its fruitlet with probability p17. Fruitlets sit on a spiral around the curve.
void place_fruitlets(const BuildContext& ctx, Spikelet& spikelet, const std::vector<double>& arc,
                     Engine& engine) {
  const auto& p = ctx.p;
  const auto& rules = ctx.rules;
  spikelet.first_fruitlet_distance_cm =
      rules.first_fruitlet == FirstFruitletReading::per_spikelet
          ? ctx.set.p14_first_fruitlet_distance_cm.sample(engine)
          : p.p14_first_fruitlet_distance_cm *
                (1.0 + clipped_normal(engine, rules.first_fruitlet_noise));
  const double spiral_phase_turns = uniform01(engine);
  const double spiral_radius_cm =
      std::max(p.p11_spikelet_radius_cm - p.p15_fruitlet_radius_cm, rules.min_spiral_radius_cm);
  const double rate = ctx.set.p16_fruitlet_gap_per_cm.a;
  const auto& curve = spikelet.curve_cm;

  // p14 is measured along the spikelet (arc length), as a grower measures a strand; a straight-line
  // reading would shorten the fruit-bearing part of the arched 2nd/3rd-epoch spikelets by a third.
  const auto first_it =
      std::upper_bound(arc.begin(), arc.end(), spikelet.first_fruitlet_distance_cm);
  if (first_it == arc.end()) return;
  const auto first = static_cast<std::size_t>(first_it - arc.begin());

  const Eigen::Vector3d outward = ctx.strand_tilt * radial(spikelet.angle_rad);
  const Eigen::Vector3d up = ctx.strand_tilt * Eigen::Vector3d::UnitZ();
  const auto expected_sites =
      static_cast<std::size_t>(rate * (spikelet.length_cm - arc[first]) * 1.25) + 8;
  spikelet.site_arc_cm.reserve(expected_sites);
  spikelet.fruitlets.reserve(expected_sites);
  // Uniform relative noise with the documented sigma: one engine call per fruitlet, no logarithm.
  const double radius_half_width = std::sqrt(3.0) * rules.fruitlet_radius_noise;
  std::size_t segment = first == 0 ? 0 : first - 1;
  for (double s = arc[first]; s <= spikelet.length_cm; s += exponential(engine, rate)) {
    spikelet.site_arc_cm.push_back(s);
    if (bernoulli(engine, p.p17_fallout_probability)) continue;
    const double radius_cm =
        p.p15_fruitlet_radius_cm * (1.0 + uniform(engine, -radius_half_width, radius_half_width));
    while (segment + 2 < curve.size() && arc[segment + 1] < s) ++segment;
    const double seg_len = arc[segment + 1] - arc[segment];
    const double w = seg_len > 0.0 ? std::clamp((s - arc[segment]) / seg_len, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d on_curve = curve[segment] + w * (curve[segment + 1] - curve[segment]);
    Eigen::Vector3d tangent = curve[segment + 1] - curve[segment];
    tangent.normalize();
    // Spiral frame: the spikelet's outward direction made perpendicular to the tangent.
    Eigen::Vector3d n1 = outward - outward.dot(tangent) * tangent;
    if (n1.squaredNorm() < 1e-8) n1 = up - up.dot(tangent) * tangent;
    n1.normalize();
    const Eigen::Vector3d n2 = tangent.cross(n1);
    const auto [sin_phi, cos_phi] = sin_cos_turns(spiral_phase_turns + s / rules.spiral_pitch_cm);
    Fruitlet fruitlet;
    fruitlet.center_cm = on_curve + spiral_radius_cm * (cos_phi * n1 + sin_phi * n2);
    fruitlet.radius_cm = radius_cm;
    fruitlet.arc_cm = s;
    spikelet.fruitlets.push_back(fruitlet);
  }
}

// Builds into `spikelet`, reusing its buffers: a generator making bunches in a loop allocates
// nothing after the first few.
void build_spikelet(const BuildContext& ctx, Cluster cluster, int slot, Engine& engine,
                    Spikelet& spikelet, std::vector<double>& arc) {
  const auto& p = ctx.p;
  const auto& rules = ctx.rules;
  const auto k = static_cast<std::size_t>(cluster);
  spikelet.site_arc_cm.clear();
  spikelet.fruitlets.clear();
  spikelet.cluster = cluster;
  spikelet.slot = slot;
  spikelet.angle_rad =
      (slot * kSlotStepDeg + clipped_normal(engine, rules.slot_angle_noise_deg)) * kDegToRad;

  // Cluster ring: an ellipse on the cone, parallel to its base; the cone narrows linearly to its
  // apex.
  const double offset_cm = p.p8_cluster_offset_fraction[k] * p.p4_hidden_rachis_length_cm;
  const double shrink = 1.0 - p.p8_cluster_offset_fraction[k];
  const Eigen::Vector3d v0(0.5 * p.p2_rachis_depth_cm * shrink * std::cos(spikelet.angle_rad),
                           0.5 * p.p1_rachis_width_cm * shrink * std::sin(spikelet.angle_rad),
                           -offset_cm);

  // Inner clusters start lower on the cone; their spikelets end at about the same level, so they
  // are shorter by the cluster's offset (thesis: higher clusters carry shorter spikelets).
  const double length_cm = std::max(
      p.p10_spikelet_length_cm * (1.0 + clipped_normal(engine, rules.spikelet_length_noise)) -
          offset_cm,
      0.25 * p.p10_spikelet_length_cm);
  const double tip_radius_cm = 0.5 * p.p12_clamp_width_cm * rules.tip_radius_share[k] *
                               (1.0 + clipped_normal(engine, rules.clamp_radius_noise));
  spikelet.typical = bernoulli(engine, rules.typical_share);

  const auto control = control_points(ctx, cluster, spikelet.angle_rad, length_cm, tip_radius_cm,
                                      spikelet.typical, v0, engine);
  // The shape turns by the strand share of p5 about V0, the base moves with the rachis, and the
  // polyline is scaled about V0 to exactly the drawn length (the shape rules fix the form, the
  // length is the spikelet's own). A Bezier curve is affine invariant, so the turn is applied to
  // the four control points, not to the 250 curve points; the turn keeps lengths, so the arc of
  // the turned curve gives the scale, applied in one pass with the move to the base.
  std::array<Eigen::Vector3d, 4> turned;
  for (std::size_t i = 0; i < 4; ++i) turned[i] = ctx.strand_tilt * (control[i] - v0);
  std::vector<Eigen::Vector3d>& curve = spikelet.curve_cm;
  bezier_into(turned, kSpikeletCurvePoints, curve);
  cumulative_arc(curve, arc);
  const double raw_length = arc.empty() ? 0.0 : arc.back();
  const double scale = raw_length > 0.0 ? length_cm / raw_length : 1.0;
  const Eigen::Vector3d base = ctx.rachis_tilt * v0;
  for (auto& point : curve) point = base + scale * point;
  for (std::size_t i = 0; i < 4; ++i) spikelet.control_cm[i] = base + scale * turned[i];
  for (auto& a : arc) a *= scale;
  spikelet.length_cm = raw_length * scale;
  place_fruitlets(ctx, spikelet, arc, engine);
}

template <typename T>
void append(std::vector<std::uint8_t>& out, const T& value) {
  static_assert(std::is_trivially_copyable_v<T>);
  const auto old = out.size();
  out.resize(old + sizeof(T));
  std::memcpy(out.data() + old, &value, sizeof(T));
}

void append_vec(std::vector<std::uint8_t>& out, const Eigen::Vector3d& v) {
  append(out, v.x());
  append(out, v.y());
  append(out, v.z());
}

}  // namespace

BunchParameters draw_parameters(const ParameterSet& set, Engine& engine) {
  BunchParameters p;
  // Fixed draw order: changing it changes every bunch of every seed.
  p.p1_rachis_width_cm = set.p1_rachis_width_cm.sample(engine);
  p.p2_rachis_depth_cm = set.p2_rachis_depth_factor.sample(engine) * p.p1_rachis_width_cm;
  p.p3_viewed_rachis_length_cm = set.p3_viewed_rachis_length_cm.sample(engine);
  p.p4_hidden_rachis_length_cm = set.p4_hidden_rachis_length_cm.sample(engine);
  p.p5_rachis_tilt_deg = set.p5_rachis_tilt_deg.sample(engine);
  p.p6_spikelet_count = static_cast<int>(std::lround(set.p6_spikelet_count.sample(engine)));
  p.p7_cluster_count = static_cast<int>(std::lround(set.p7_cluster_count.sample(engine)));
  p.p8_cluster_offset_fraction = set.p8_cluster_offset_fraction;
  p.p9_cluster_share = set.p9_cluster_share;
  p.p10_spikelet_length_cm = set.p10_spikelet_length_cm.sample(engine);
  p.p11_spikelet_radius_cm = set.p11_spikelet_radius_cm.sample(engine);
  p.p12_clamp_width_cm = set.p12_clamp_width_cm.sample(engine);
  p.p14_first_fruitlet_distance_cm = set.p14_first_fruitlet_distance_cm.sample(engine);
  p.p15_fruitlet_radius_cm = set.p15_fruitlet_radius_cm.sample(engine);
  p.p17_fallout_probability = set.p17_fallout_probability.a;  // a probability, applied per fruitlet
  p.p18_bending = set.p18_bending.sample(engine);
  return p;
}

std::vector<Eigen::Vector3d> bezier_points(const std::array<Eigen::Vector3d, 4>& control,
                                           int points) {
  std::vector<Eigen::Vector3d> out;
  bezier_into(control, points, out);
  return out;
}

void generate_bunch(Whorl whorl, Epoch epoch, Engine& engine, Bunch& bunch,
                    const GeometryRules& rules) {
  const ParameterSet& set = table2(whorl, epoch);
  bunch.seed = 0;
  bunch.whorl = whorl;
  bunch.epoch = epoch;
  bunch.parameters = draw_parameters(set, engine);
  const BunchParameters& p = bunch.parameters;

  bunch.rachis.width_cm = p.p1_rachis_width_cm;
  bunch.rachis.depth_cm = p.p2_rachis_depth_cm;
  bunch.rachis.viewed_length_cm = p.p3_viewed_rachis_length_cm;
  bunch.rachis.hidden_length_cm = p.p4_hidden_rachis_length_cm;
  bunch.rachis.rotation =
      Eigen::AngleAxisd(p.p5_rachis_tilt_deg * kDegToRad, Eigen::Vector3d::UnitX())
          .toRotationMatrix();

  // Tilt p5 turns the rachis about the bundling point; each spikelet's base rides on the tilted
  // cone, while its shape turns by only a share of the tilt: the fruit's weight pulls the strands
  // back toward the vertical (a rigid turn would make 60-90 degree bunches stick out sideways).
  const Eigen::Matrix3d strand_tilt =
      Eigen::AngleAxisd(rules.strand_tilt_share * p.p5_rachis_tilt_deg * kDegToRad,
                        Eigen::Vector3d::UnitX())
          .toRotationMatrix();
  const BuildContext ctx{set, p, rules, epoch, bunch.rachis.rotation, strand_tilt};
  std::vector<double> arc;
  arc.reserve(kSpikeletCurvePoints);
  std::size_t used = 0;
  for (int k = 0; k < kClusterCount; ++k) {
    // Each 3-degree slot is filled with the probability that makes the expected count p9 * p6.
    const double fill =
        std::min(1.0, p.p9_cluster_share[static_cast<std::size_t>(k)] * p.p6_spikelet_count /
                          static_cast<double>(kSlotsPerCluster));
    int filled = 0;
    for (int slot = 0; slot < kSlotsPerCluster; ++slot) {
      if (!bernoulli(engine, fill)) continue;
      if (used == bunch.spikelets.size()) bunch.spikelets.emplace_back();
      build_spikelet(ctx, static_cast<Cluster>(k), slot, engine, bunch.spikelets[used], arc);
      ++used;
      ++filled;
    }
    bunch.spikelets_per_cluster[static_cast<std::size_t>(k)] = filled;
  }
  bunch.spikelets.resize(used);

  // Outcomes p13 and p16.
  double bottom_fruitlets = 0.0;
  double gap_sum = 0.0;
  std::size_t gaps = 0;
  for (const auto& spikelet : bunch.spikelets) {
    if (spikelet.cluster == Cluster::bottom)
      bottom_fruitlets += static_cast<double>(spikelet.fruitlets.size());
    for (std::size_t i = 1; i < spikelet.site_arc_cm.size(); ++i) {
      gap_sum += spikelet.site_arc_cm[i] - spikelet.site_arc_cm[i - 1];
      ++gaps;
    }
  }
  const int bottom = bunch.spikelets_per_cluster[0];
  bunch.parameters.p13_fruitlets_per_bottom_spikelet = bottom > 0 ? bottom_fruitlets / bottom : 0.0;
  bunch.parameters.p16_mean_fruitlet_gap_cm = gaps > 0 ? gap_sum / static_cast<double>(gaps) : 0.0;
}

void generate_bunch(Whorl whorl, Epoch epoch, std::uint64_t seed, Bunch& bunch,
                    const GeometryRules& rules) {
  Engine engine(seed);
  generate_bunch(whorl, epoch, engine, bunch, rules);
  bunch.seed = seed;
}

Bunch generate_bunch(Whorl whorl, Epoch epoch, Engine& engine, const GeometryRules& rules) {
  Bunch bunch;
  generate_bunch(whorl, epoch, engine, bunch, rules);
  return bunch;
}

Bunch generate_bunch(Whorl whorl, Epoch epoch, std::uint64_t seed, const GeometryRules& rules) {
  Bunch bunch;
  generate_bunch(whorl, epoch, seed, bunch, rules);
  return bunch;
}

int count_fruitlets(const Bunch& bunch) {
  std::size_t total = 0;
  for (const auto& spikelet : bunch.spikelets) total += spikelet.fruitlets.size();
  return static_cast<int>(total);
}

std::vector<std::uint8_t> serialize(const Bunch& bunch) {
  std::vector<std::uint8_t> out;
  out.reserve(1U << 20U);
  append(out, bunch.seed);
  append(out, static_cast<std::int32_t>(bunch.whorl));
  append(out, static_cast<std::int32_t>(bunch.epoch));
  const auto& p = bunch.parameters;
  for (double v :
       {p.p1_rachis_width_cm, p.p2_rachis_depth_cm, p.p3_viewed_rachis_length_cm,
        p.p4_hidden_rachis_length_cm, p.p5_rachis_tilt_deg, p.p10_spikelet_length_cm,
        p.p11_spikelet_radius_cm, p.p12_clamp_width_cm, p.p13_fruitlets_per_bottom_spikelet,
        p.p14_first_fruitlet_distance_cm, p.p15_fruitlet_radius_cm, p.p16_mean_fruitlet_gap_cm,
        p.p17_fallout_probability, p.p18_bending}) {
    append(out, v);
  }
  append(out, static_cast<std::int32_t>(p.p6_spikelet_count));
  append(out, static_cast<std::int32_t>(p.p7_cluster_count));
  for (double v : p.p8_cluster_offset_fraction) append(out, v);
  for (double v : p.p9_cluster_share) append(out, v);
  for (Eigen::Index i = 0; i < 9; ++i) append(out, bunch.rachis.rotation(i / 3, i % 3));
  append(out, static_cast<std::uint64_t>(bunch.spikelets.size()));
  for (const auto& s : bunch.spikelets) {
    append(out, static_cast<std::int32_t>(s.cluster));
    append(out, static_cast<std::int32_t>(s.slot));
    append(out, s.angle_rad);
    append(out, static_cast<std::uint8_t>(s.typical ? 1 : 0));
    for (const auto& v : s.control_cm) append_vec(out, v);
    for (const auto& v : s.curve_cm) append_vec(out, v);
    append(out, s.length_cm);
    append(out, s.first_fruitlet_distance_cm);
    append(out, static_cast<std::uint64_t>(s.site_arc_cm.size()));
    for (double a : s.site_arc_cm) append(out, a);
    append(out, static_cast<std::uint64_t>(s.fruitlets.size()));
    for (const auto& f : s.fruitlets) {
      append_vec(out, f.center_cm);
      append(out, f.radius_cm);
      append(out, f.arc_cm);
    }
  }
  return out;
}

}  // namespace datethin::bunch
