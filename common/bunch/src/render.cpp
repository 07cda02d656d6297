// Software renderer for the synthetic camera. Spheres (fruitlets, and strands as chains of small
// spheres) are splatted with exact per-pixel depth; the rachis (elliptical cylinder and cone) is
// ray-cast. A float z-buffer gives the depth order; shading is Lambert plus a Phong highlight on
// the fruitlets, lit from the sky. Float arithmetic: images are deterministic for a build, and no
// ground truth depends on them.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "datethin/bunch/camera.hpp"

namespace datethin::bunch {
namespace {

struct Rgb {
  float r, g, b;
};

struct Shading {
  Eigen::Vector3f light;    // unit, camera frame, toward the light
  Eigen::Vector3f halfway;  // Blinn half vector for a viewer along -z
  float ambient{0.40F};
  float diffuse{0.72F};
};

inline std::uint8_t to_byte(float v) {
  return static_cast<std::uint8_t>(std::clamp(v, 0.0F, 255.0F));
}

// Cheap deterministic hash for per-fruitlet colour jitter (no engine: rendering must not change
// what a seed means).
inline float hash_unit(std::uint32_t x) {
  x ^= x >> 16U;
  x *= 0x7feb352dU;
  x ^= x >> 15U;
  x *= 0x846ca68bU;
  x ^= x >> 16U;
  return static_cast<float>(x & 0xFFFFU) / 65535.0F;
}

class Canvas {
 public:
  Canvas(cv::Mat& image, std::vector<float>& depth, const PinholeCamera& camera,
         const Shading& shading)
      : image_(image),
        depth_(depth),
        camera_(camera),
        shading_(shading),
        fx_(static_cast<float>(camera.fx_px)),
        fy_(static_cast<float>(camera.fy_px)),
        cx_(static_cast<float>(camera.cx_px)),
        cy_(static_cast<float>(camera.cy_px)) {}

  // A sphere at camera-frame centre c (m) with radius r (m).
  void sphere(const Eigen::Vector3f& c, float r, const Rgb& colour, float specular,
              float min_radius_px) {
    if (c.z() <= r + 0.01F) return;
    const float inv_z = 1.0F / c.z();
    const float u = fx_ * c.x() * inv_z + cx_;
    const float v = fy_ * c.y() * inv_z + cy_;
    const float rx = std::max(fx_ * r * inv_z, min_radius_px);
    const float ry = std::max(fy_ * r * inv_z, min_radius_px);
    const int x0 = std::max(0, static_cast<int>(std::floor(u - rx)));
    const int x1 = std::min(camera_.width_px - 1, static_cast<int>(std::ceil(u + rx)));
    const int y0 = std::max(0, static_cast<int>(std::floor(v - ry)));
    const int y1 = std::min(camera_.height_px - 1, static_cast<int>(std::ceil(v + ry)));
    if (x0 > x1 || y0 > y1) return;
    const float inv_rx = 1.0F / rx;
    const float inv_ry = 1.0F / ry;
    const Eigen::Vector3f& l = shading_.light;
    const Eigen::Vector3f& h = shading_.halfway;
    const float nearest = c.z() - r;
    for (int y = y0; y <= y1; ++y) {
      const float dy = (static_cast<float>(y) - v) * inv_ry;
      const float dy2 = dy * dy;
      if (dy2 >= 1.0F) continue;
      // Only the pixels of this row inside the disc.
      const float half = rx * std::sqrt(1.0F - dy2);
      const int xa = std::max(x0, static_cast<int>(std::ceil(u - half)));
      const int xb = std::min(x1, static_cast<int>(std::floor(u + half)));
      float* zrow =
          depth_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(camera_.width_px);
      auto* prow = image_.ptr<std::uint8_t>(y);
      for (int x = xa; x <= xb; ++x) {
        // Spheres come front to back: most hidden pixels fail here, before any square root.
        if (nearest >= zrow[x]) continue;
        const float dx = (static_cast<float>(x) - u) * inv_rx;
        const float d2 = dx * dx + dy2;
        if (d2 >= 1.0F) continue;
        const float nz = std::sqrt(1.0F - d2);
        const float z = c.z() - r * nz;
        if (z >= zrow[x]) continue;
        zrow[x] = z;
        // Normal (dx, dy, -nz) in camera coordinates.
        const float lambert = std::max(0.0F, dx * l.x() + dy * l.y() - nz * l.z());
        const float intensity = shading_.ambient + shading_.diffuse * lambert;
        float highlight = 0.0F;
        if (specular > 0.0F) {
          float s = std::max(0.0F, dx * h.x() + dy * h.y() - nz * h.z());
          s *= s;
          s *= s;
          s *= s;
          s *= s;  // ^16
          highlight = specular * 255.0F * s;
        }
        std::uint8_t* px = prow + 3 * x;
        px[0] = to_byte(colour.b * intensity + highlight);
        px[1] = to_byte(colour.g * intensity + highlight);
        px[2] = to_byte(colour.r * intensity + highlight);
      }
    }
  }

  // The rachis, ray-cast in its own frame (cm): elliptical cylinder z in [0, p3], cone z in [-p4,
  // 0]. local_T_camera maps camera coordinates (m) to rachis-local cm; camera_R_local turns normals
  // back.
  void rachis(const Rachis& rachis, const Eigen::Isometry3d& camera_T_local_m, const Rgb& colour) {
    const double a = 0.5 * rachis.depth_cm;
    const double b = 0.5 * rachis.width_cm;
    const double top = rachis.viewed_length_cm;
    const double cone = rachis.hidden_length_cm;
    // Screen bounding box from the corners of the local box.
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1) ? a : -a, (i & 2) ? b : -b, (i & 4) ? top : -cone);
      const Eigen::Vector3d p = camera_T_local_m * (0.01 * corner);
      if (p.z() <= 0.01) return;
      u0 = std::min(u0, camera_.fx_px * p.x() / p.z() + camera_.cx_px);
      u1 = std::max(u1, camera_.fx_px * p.x() / p.z() + camera_.cx_px);
      v0 = std::min(v0, camera_.fy_px * p.y() / p.z() + camera_.cy_px);
      v1 = std::max(v1, camera_.fy_px * p.y() / p.z() + camera_.cy_px);
    }
    const int x0 = std::max(0, static_cast<int>(std::floor(u0)));
    const int x1 = std::min(camera_.width_px - 1, static_cast<int>(std::ceil(u1)));
    const int y0 = std::max(0, static_cast<int>(std::floor(v0)));
    const int y1 = std::min(camera_.height_px - 1, static_cast<int>(std::ceil(v1)));
    const Eigen::Isometry3d local_T_camera = camera_T_local_m.inverse(Eigen::Isometry);
    const Eigen::Vector3d origin = local_T_camera.translation() * 100.0;  // camera centre, local cm
    const Eigen::Matrix3d to_local = local_T_camera.linear() * 100.0;
    const Eigen::Matrix3d normal_to_camera = camera_T_local_m.linear();
    const double ia2 = 1.0 / (a * a);
    const double ib2 = 1.0 / (b * b);
    const double ic2 = 1.0 / (cone * cone);
    for (int y = y0; y <= y1; ++y) {
      float* zrow =
          depth_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(camera_.width_px);
      auto* prow = image_.ptr<std::uint8_t>(y);
      for (int x = x0; x <= x1; ++x) {
        // Ray o + t d with the camera-frame direction's z = 1, so t (m) is the depth.
        const Eigen::Vector3d dir_cam((x - camera_.cx_px) / camera_.fx_px,
                                      (y - camera_.cy_px) / camera_.fy_px, 1.0);
        const Eigen::Vector3d d = to_local * dir_cam;  // local cm per metre of depth
        double best_t = std::numeric_limits<double>::infinity();
        Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
        // Cylinder.
        {
          const double qa = d.x() * d.x() * ia2 + d.y() * d.y() * ib2;
          const double qb = 2.0 * (origin.x() * d.x() * ia2 + origin.y() * d.y() * ib2);
          const double qc = origin.x() * origin.x() * ia2 + origin.y() * origin.y() * ib2 - 1.0;
          const double disc = qb * qb - 4.0 * qa * qc;
          if (qa > 0.0 && disc >= 0.0) {
            const double sq = std::sqrt(disc);
            for (double t : {(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)}) {
              const Eigen::Vector3d p = origin + t * d;
              if (t > 0.0 && p.z() >= 0.0 && p.z() <= top) {
                best_t = t;
                best_n = Eigen::Vector3d(p.x() * ia2, p.y() * ib2, 0.0);
                break;
              }
            }
          }
        }
        // Cone: x^2/a^2 + y^2/b^2 = (1 + z/p4)^2.
        {
          const double s0 = 1.0 + origin.z() / cone;
          const double sd = d.z() / cone;
          const double qa = d.x() * d.x() * ia2 + d.y() * d.y() * ib2 - sd * sd;
          const double qb = 2.0 * (origin.x() * d.x() * ia2 + origin.y() * d.y() * ib2 - s0 * sd);
          const double qc = origin.x() * origin.x() * ia2 + origin.y() * origin.y() * ib2 - s0 * s0;
          const double disc = qb * qb - 4.0 * qa * qc;
          if (std::abs(qa) > 1e-12 && disc >= 0.0) {
            const double sq = std::sqrt(disc);
            double t_lo = (-qb - sq) / (2.0 * qa);
            double t_hi = (-qb + sq) / (2.0 * qa);
            if (t_lo > t_hi) std::swap(t_lo, t_hi);
            for (double t : {t_lo, t_hi}) {
              const Eigen::Vector3d p = origin + t * d;
              if (t > 0.0 && p.z() >= -cone && p.z() <= 0.0) {
                if (t < best_t) {
                  best_t = t;
                  best_n =
                      Eigen::Vector3d(p.x() * ia2, p.y() * ib2, -(1.0 + p.z() / cone) * ic2 * cone);
                }
                break;
              }
            }
          }
        }
        if (!std::isfinite(best_t)) continue;
        const auto z = static_cast<float>(best_t);
        if (z >= zrow[x]) continue;
        zrow[x] = z;
        Eigen::Vector3d n = normal_to_camera * best_n.normalized();
        if (n.dot(dir_cam) > 0.0) n = -n;  // inside surface seen through the open end
        const float lambert = std::max(0.0F, n.cast<float>().dot(shading_.light));
        const float intensity = shading_.ambient + shading_.diffuse * lambert;
        std::uint8_t* px = prow + 3 * x;
        px[0] = to_byte(colour.b * intensity);
        px[1] = to_byte(colour.g * intensity);
        px[2] = to_byte(colour.r * intensity);
      }
    }
  }

 private:
  cv::Mat& image_;
  std::vector<float>& depth_;
  const PinholeCamera& camera_;
  const Shading& shading_;
  float fx_, fy_, cx_, cy_;
};

void fill_sky(cv::Mat& image, const cv::Vec3f& top_bgr, const cv::Vec3f& bottom_bgr) {
  for (int y = 0; y < image.rows; ++y) {
    const float w = static_cast<float>(y) / static_cast<float>(std::max(1, image.rows - 1));
    const cv::Vec3f c = top_bgr * (1.0F - w) + bottom_bgr * w;
    image.row(y).setTo(cv::Scalar(c[0], c[1], c[2]));
  }
}

cv::Scalar jitter(const cv::Scalar& base, Engine& engine, double amount) {
  const double f = 1.0 + uniform(engine, -amount, amount);
  return {base[0] * f, base[1] * f, base[2] * f};
}

// A palm frond: a curved midrib with leaflets on both sides.
void draw_frond(cv::Mat& image, Engine& engine, double scale) {
  const double w = image.cols;
  const double h = image.rows;
  const bool from_left = bernoulli(engine, 0.5);
  const cv::Point2d start(
      from_left ? uniform(engine, -0.1, 0.2) * w : uniform(engine, 0.8, 1.1) * w,
      uniform(engine, -0.1, 0.5) * h);
  const double angle = (from_left ? 0.0 : std::numbers::pi) + uniform(engine, -0.5, 0.9);
  const double length = uniform(engine, 0.4, 0.9) * w;
  const double droop = uniform(engine, 0.1, 0.5) * length;
  const cv::Scalar rib = jitter(cv::Scalar(60, 110, 90), engine, 0.2);
  const cv::Scalar leaf = jitter(cv::Scalar(50, 120, 70), engine, 0.3);
  const int steps = 40;
  const double leaflet = uniform(engine, 0.06, 0.14) * w;
  cv::Point2d previous = start;
  for (int i = 1; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const cv::Point2d p(start.x + std::cos(angle) * length * t,
                        start.y + std::sin(angle) * length * t + droop * t * t);
    cv::line(image, previous, p, rib, std::max(1, static_cast<int>(4 * scale * (1.0 - 0.7 * t))),
             cv::LINE_AA);
    const cv::Point2d dir = (p - previous) * (1.0 / std::max(1e-6, cv::norm(p - previous)));
    for (int side = -1; side <= 1; side += 2) {
      const double spread = 0.9 + uniform(engine, -0.15, 0.15);
      const double ca = std::cos(side * spread);
      const double sa = std::sin(side * spread);
      const cv::Point2d leaf_dir(dir.x * ca - dir.y * sa, dir.x * sa + dir.y * ca + 0.35);
      const double len = leaflet * (1.0 - 0.6 * t) * uniform(engine, 0.8, 1.2);
      cv::line(image, p, p + leaf_dir * len, leaf, std::max(1, static_cast<int>(3 * scale)),
               cv::LINE_AA);
    }
    previous = p;
  }
}

// A distant bunch: stalk, strands fanning down, small fruitlet dots; hazed toward the sky colour.
void draw_far_bunch(cv::Mat& image, Engine& engine, double scale) {
  const double w = image.cols;
  const double h = image.rows;
  const cv::Point2d top(uniform(engine, 0.05, 0.95) * w, uniform(engine, -0.05, 0.45) * h);
  const double size = uniform(engine, 0.18, 0.4) * h;
  const double width = size * uniform(engine, 0.3, 0.7);
  const cv::Scalar strand(70, 150, 205);
  const cv::Scalar fruit = jitter(cv::Scalar(70, 165, 150), engine, 0.2);
  cv::line(image, top - cv::Point2d(uniform(engine, -0.1, 0.1) * size, 0.3 * size), top,
           cv::Scalar(60, 120, 170), std::max(1, static_cast<int>(5 * scale)), cv::LINE_AA);
  const int strands = static_cast<int>(uniform(engine, 25, 45));
  for (int i = 0; i < strands; ++i) {
    const double spread = uniform(engine, -1.0, 1.0);
    const cv::Point2d tip(top.x + spread * width, top.y + size * uniform(engine, 0.75, 1.0));
    const cv::Point2d mid(top.x + 0.6 * spread * width, top.y + 0.45 * size);
    cv::line(image, top, mid, strand, 1, cv::LINE_AA);
    cv::line(image, mid, tip, strand, 1, cv::LINE_AA);
    const int dots = static_cast<int>(uniform(engine, 6, 14));
    for (int k = 0; k < dots; ++k) {
      const double t = uniform(engine, 0.35, 1.0);
      const cv::Point2d p =
          t < 0.45 ? top + (mid - top) * (t / 0.45) : mid + (tip - mid) * ((t - 0.45) / 0.55);
      cv::circle(image, p, std::max(1, static_cast<int>(4 * scale)), jitter(fruit, engine, 0.15),
                 cv::FILLED, cv::LINE_AA);
    }
  }
}

void draw_trunk(cv::Mat& image, Engine& engine, double scale) {
  const double w = image.cols;
  const int x = static_cast<int>(uniform(engine, 0.0, 1.0) * w);
  const int half = static_cast<int>(uniform(engine, 50, 110) * scale);
  const cv::Scalar bark(55, 85, 115);
  cv::rectangle(image, cv::Point(x - half, 0), cv::Point(x + half, image.rows), bark, cv::FILLED);
  // Leaf-base scars: the diamond pattern of a date palm trunk.
  const int step = std::max(6, static_cast<int>(28 * scale));
  for (int y = static_cast<int>(uniform(engine, 0, step)); y < image.rows; y += step) {
    cv::line(image, cv::Point(x - half, y), cv::Point(x, y + step / 2), cv::Scalar(40, 62, 85),
             std::max(1, static_cast<int>(3 * scale)));
    cv::line(image, cv::Point(x, y + step / 2), cv::Point(x + half, y), cv::Scalar(40, 62, 85),
             std::max(1, static_cast<int>(3 * scale)));
  }
}

void draw_clutter(cv::Mat& image, std::uint64_t seed) {
  Engine engine(mix_seed(seed ^ 0xC1077E5ULL));
  const double scale = image.cols / 1280.0;
  fill_sky(image, cv::Vec3f(235, 190, 140), cv::Vec3f(225, 220, 210));
  const int trunks = static_cast<int>(uniform(engine, 0, 2.2));
  for (int i = 0; i < trunks; ++i) draw_trunk(image, engine, scale);
  const int far_bunches = static_cast<int>(uniform(engine, 2, 5));
  for (int i = 0; i < far_bunches; ++i) draw_far_bunch(image, engine, scale);
  const int fronds = static_cast<int>(uniform(engine, 4, 9));
  for (int i = 0; i < fronds; ++i) draw_frond(image, engine, scale);
  // Haze: the background is farther than the bunch; soften it.
  cv::blur(image, image, cv::Size(3, 3));
}

}  // namespace

void BunchRenderer::render(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                           const PinholeCamera& camera, const RenderOptions& options,
                           cv::Mat& image) {
  image.create(camera.height_px, camera.width_px, CV_8UC3);
  depth_.assign(
      static_cast<std::size_t>(camera.width_px) * static_cast<std::size_t>(camera.height_px),
      std::numeric_limits<float>::infinity());
  if (options.clutter) {
    draw_clutter(image, options.clutter_seed);
  } else {
    fill_sky(image, cv::Vec3f(232, 214, 196), cv::Vec3f(214, 208, 202));
  }

  const Eigen::Isometry3d camera_T_base = camera.base_T_camera.inverse(Eigen::Isometry);
  const Eigen::Isometry3d camera_T_bunch = camera_T_base * base_T_bunch;
  // Light from the sky, slightly from the robot's side and the left.
  const Eigen::Vector3d light_base = Eigen::Vector3d(-0.6, 0.35, 1.0).normalized();
  Shading shading;
  shading.light = (camera_T_base.linear() * light_base).cast<float>();
  shading.halfway = (shading.light + Eigen::Vector3f(0, 0, -1)).normalized();
  Canvas canvas(image, depth_, camera, shading);

  const Eigen::Matrix3f r =
      (camera_T_bunch.linear() * 0.01).cast<float>();  // cm -> m, bunch -> camera
  const Eigen::Vector3f t = camera_T_bunch.translation().cast<float>();
  const auto to_cam = [&](const Eigen::Vector3d& p_cm) -> Eigen::Vector3f {
    return r * p_cm.cast<float>() + t;
  };

  Eigen::Isometry3d camera_T_local_m = camera_T_bunch;
  camera_T_local_m.linear() = camera_T_bunch.linear() * bunch.rachis.rotation;
  // camera_T_local_m maps metres; the canvas scales cm itself.
  canvas.rachis(bunch.rachis, camera_T_local_m, Rgb{176, 122, 52});

  static constexpr std::array<float, kClusterCount> cluster_shade{1.0F, 0.86F, 0.74F};
  // Fruitlets: green in the 1st epoch, turning yellow-green later; darker deep inside the bunch.
  static constexpr std::array<Rgb, 3> epoch_colour{
      {{118, 158, 58}, {146, 166, 54}, {170, 168, 60}}};
  const Rgb base = epoch_colour[static_cast<std::size_t>(static_cast<int>(bunch.epoch) - 1)];
  const Eigen::Vector3d axis = bunch.rachis.axis();
  const double spread_cm = std::max(1.0, 0.5 * bunch.parameters.p12_clamp_width_cm);
  std::uint32_t index = static_cast<std::uint32_t>(bunch.seed);
  splats_.clear();
  for (const auto& spikelet : bunch.spikelets) {
    const float shade = cluster_shade[static_cast<std::size_t>(spikelet.cluster)];
    for (const auto& f : spikelet.fruitlets) {
      const double off_axis = (f.center_cm - f.center_cm.dot(axis) * axis).norm();
      const float occlusion = static_cast<float>(0.62 + 0.38 * std::min(1.0, off_axis / spread_cm));
      const float j = 0.9F + 0.2F * hash_unit(++index);
      const float k = shade * occlusion * j;
      const Eigen::Vector3f c = to_cam(f.center_cm);
      splats_.push_back({c.x(), c.y(), c.z(), static_cast<float>(0.01 * f.radius_cm), base.r * k,
                         base.g * k, base.b * k});
    }
  }
  // Front to back, so the z-test rejects hidden fruit early (stable: equal depths keep bunch
  // order).
  std::stable_sort(splats_.begin(), splats_.end(),
                   [](const Splat& a, const Splat& b) { return a.z < b.z; });
  for (const auto& f : splats_)
    canvas.sphere(Eigen::Vector3f(f.x, f.y, f.z), f.radius, Rgb{f.r, f.g, f.b}, 0.35F, 0.8F);

  const float strand_m = static_cast<float>(0.01 * options.rules.strand_radius_cm);
  const Rgb strand_colour{222, 164, 62};
  for (const auto& spikelet : bunch.spikelets) {
    const float shade = cluster_shade[static_cast<std::size_t>(spikelet.cluster)];
    const Rgb c{strand_colour.r * shade, strand_colour.g * shade, strand_colour.b * shade};
    for (const auto& p : spikelet.curve_cm) canvas.sphere(to_cam(p), strand_m, c, 0.0F, 0.8F);
  }
}

cv::Mat BunchRenderer::render(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                              const PinholeCamera& camera, const RenderOptions& options) {
  cv::Mat image;
  render(bunch, base_T_bunch, camera, options, image);
  return image;
}

cv::Mat render_bunch(const Bunch& bunch, const Eigen::Isometry3d& base_T_bunch,
                     const PinholeCamera& camera, const RenderOptions& options) {
  BunchRenderer renderer;
  return renderer.render(bunch, base_T_bunch, camera, options);
}

}  // namespace datethin::bunch
