// The colour test of segmentation (DESIGN 4.3): each pixel's material from its hue and saturation.
// Internal to the vision library. classify() is the definition, one pixel at a time; classify_row()
// gives every pixel of a row the material classify() gives it, with the widest vector kernel the
// CPU has (AVX2, else OpenCV's 128-bit universal intrinsics).
#pragma once

#include <algorithm>
#include <cstdint>

#include "datethin/vision/perception.hpp"

namespace datethin::vision::colour {

enum Material : std::uint8_t { other = 0, strand = 1, fruit = 2, rachis = 3 };

struct Bands {
  float strand_lo, strand_hi, strand_s;
  float fruit_lo, fruit_hi, fruit_s;
  float rachis_lo, rachis_hi, rachis_s;
  float value_min;
  float any_s;  // the lowest saturation of any band: cheap early rejection of sky and haze
};

inline Bands bands_of(const ColourModel& c) {
  Bands b{};
  b.strand_lo = static_cast<float>(c.strand_hue_min_deg);
  b.strand_hi = static_cast<float>(c.strand_hue_max_deg);
  b.strand_s = static_cast<float>(c.strand_saturation_min);
  b.fruit_lo = static_cast<float>(c.fruit_hue_min_deg);
  b.fruit_hi = static_cast<float>(c.fruit_hue_max_deg);
  b.fruit_s = static_cast<float>(c.fruit_saturation_min);
  b.rachis_lo = static_cast<float>(c.rachis_hue_min_deg);
  b.rachis_hi = static_cast<float>(c.rachis_hue_max_deg);
  b.rachis_s = static_cast<float>(c.rachis_saturation_min);
  b.value_min = static_cast<float>(c.value_min);
  b.any_s = std::min({b.strand_s, b.fruit_s, b.rachis_s});
  return b;
}

// Hue in degrees computed in float from the 8-bit channels: OpenCV's 8-bit HSV quantises hue to
// 2 degrees, too coarse for the 4 degrees between strand and rachis. The brightest channel is found
// first so sky (blue brightest) leaves after two comparisons; the float arithmetic is the same for
// every pixel that reaches it.
[[gnu::always_inline]] inline Material classify(int bl, int gr, int rd, const Bands& b) {
  int mx;
  int mn;
  bool red_max;
  if (rd >= gr && rd >= bl) {
    if (gr < bl) return other;  // hue above 300 degrees: in no band
    mx = rd;
    mn = bl;
    red_max = true;
  } else if (gr >= bl) {
    mx = gr;
    mn = std::min(rd, bl);
    red_max = false;
  } else {
    return other;  // blue is brightest: sky
  }
  const auto v = static_cast<float>(mx);
  if (v < b.value_min) return other;
  const auto d = static_cast<float>(mx - mn);
  if (d < b.any_s * v) return other;
  const float h = red_max ? 60.0F * static_cast<float>(gr - bl) / d
                          : 60.0F * (2.0F + static_cast<float>(bl - rd) / d);
  const float s = d / v;
  if (h >= b.strand_lo && h <= b.strand_hi && s >= b.strand_s) return strand;
  if (h >= b.fruit_lo && h <= b.fruit_hi && s >= b.fruit_s) return fruit;
  if (h >= b.rachis_lo && h < b.rachis_hi && s >= b.rachis_s) return rachis;
  return other;
}

/// Materials of `count` pixels of one bgr8 row: bit for bit what classify() gives each.
void classify_row(const std::uint8_t* bgr, std::uint8_t* materials, int count, const Bands& b);

}  // namespace datethin::vision::colour
