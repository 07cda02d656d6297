// The colour test's vector kernels and the choice between them (colour_classes.hpp).
#include "colour_classes.hpp"

#include <cstdlib>
#include <cstring>

#include <opencv2/core/hal/intrin.hpp>

#if CV_SIMD128 && defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define DATETHIN_COLOUR_AVX2 1
#endif

namespace datethin::vision {
namespace colour {
namespace {

#if CV_SIMD128
// classify() on 16 pixels at once with OpenCV's universal intrinsics (SSE2 here, the build's
// baseline): the same single-precision operations in the same order, so every pixel gets the
// material the scalar classify() gives it (the Segmentation reference tests).
struct BandsSimd {
  explicit BandsSimd(const Bands& b)
      : strand_lo(cv::v_setall_f32(b.strand_lo)),
        strand_hi(cv::v_setall_f32(b.strand_hi)),
        strand_s(cv::v_setall_f32(b.strand_s)),
        fruit_lo(cv::v_setall_f32(b.fruit_lo)),
        fruit_hi(cv::v_setall_f32(b.fruit_hi)),
        fruit_s(cv::v_setall_f32(b.fruit_s)),
        rachis_lo(cv::v_setall_f32(b.rachis_lo)),
        rachis_hi(cv::v_setall_f32(b.rachis_hi)),
        rachis_s(cv::v_setall_f32(b.rachis_s)),
        value_min(cv::v_setall_f32(b.value_min)),
        any_s(cv::v_setall_f32(b.any_s)) {}
  cv::v_float32x4 strand_lo, strand_hi, strand_s, fruit_lo, fruit_hi, fruit_s, rachis_lo, rachis_hi,
      rachis_s, value_min, any_s;
};

[[gnu::always_inline]] inline cv::v_int32x4 classify4(const cv::v_float32x4& bl,
                                                      const cv::v_float32x4& gr,
                                                      const cv::v_float32x4& rd,
                                                      const BandsSimd& b) {
  const cv::v_float32x4 zero = cv::v_setzero_f32();
  const cv::v_float32x4 red_max = (rd >= gr) & (rd >= bl);
  const cv::v_float32x4 green_max = cv::v_select(red_max, zero, gr >= bl);
  // In a band: red brightest with green above blue (hue below 300 degrees), or green brightest.
  const cv::v_float32x4 hued = (red_max & (gr >= bl)) | green_max;
  const cv::v_float32x4 mx = cv::v_max(rd, cv::v_max(gr, bl));
  const cv::v_float32x4 mn = cv::v_select(red_max, bl, cv::v_min(rd, bl));
  const cv::v_float32x4 d = mx - mn;
  const cv::v_float32x4 pass = hued & (mx >= b.value_min) & (d >= b.any_s * mx);
  if (!cv::v_check_any(cv::v_reinterpret_as_s32(pass)))
    return cv::v_setzero_s32();  // sky, haze: no division
  const cv::v_float32x4 sixty = cv::v_setall_f32(60.0F);
  const cv::v_float32x4 h_red = (sixty * (gr - bl)) / d;
  const cv::v_float32x4 h_green = sixty * (cv::v_setall_f32(2.0F) + (bl - rd) / d);
  const cv::v_float32x4 h = cv::v_select(red_max, h_red, h_green);
  const cv::v_float32x4 s = d / mx;
  const cv::v_float32x4 is_strand = (h >= b.strand_lo) & (h <= b.strand_hi) & (s >= b.strand_s);
  const cv::v_float32x4 is_fruit = (h >= b.fruit_lo) & (h <= b.fruit_hi) & (s >= b.fruit_s);
  const cv::v_float32x4 is_rachis = (h >= b.rachis_lo) & (h < b.rachis_hi) & (s >= b.rachis_s);
  const cv::v_float32x4 code =
      cv::v_select(is_strand, cv::v_setall_f32(strand),
                   cv::v_select(is_fruit, cv::v_setall_f32(fruit),
                                cv::v_select(is_rachis, cv::v_setall_f32(rachis), zero)));
  return cv::v_trunc(cv::v_select(pass, code, zero));
}

[[gnu::always_inline]] inline void to_float(const cv::v_uint8x16& v, cv::v_float32x4 (&out)[4]) {
  cv::v_uint16x8 lo;
  cv::v_uint16x8 hi;
  cv::v_expand(v, lo, hi);
  cv::v_uint32x4 q[4];
  cv::v_expand(lo, q[0], q[1]);
  cv::v_expand(hi, q[2], q[3]);
  for (int i = 0; i < 4; ++i) out[i] = cv::v_cvt_f32(cv::v_reinterpret_as_s32(q[i]));
}

// Materials of `count` pixels (a multiple of 16) of one row.
void classify_run_sse(const std::uint8_t* bgr, std::uint8_t* materials, int count,
                      const Bands& bands) {
  const BandsSimd b(bands);
  for (int x = 0; x < count; x += 16, bgr += 48) {
    cv::v_uint8x16 bl8;
    cv::v_uint8x16 gr8;
    cv::v_uint8x16 rd8;
    cv::v_load_deinterleave(bgr, bl8, gr8, rd8);
    cv::v_float32x4 bl[4];
    cv::v_float32x4 gr[4];
    cv::v_float32x4 rd[4];
    to_float(bl8, bl);
    to_float(gr8, gr);
    to_float(rd8, rd);
    const cv::v_int16x8 lo =
        cv::v_pack(classify4(bl[0], gr[0], rd[0], b), classify4(bl[1], gr[1], rd[1], b));
    const cv::v_int16x8 hi =
        cv::v_pack(classify4(bl[2], gr[2], rd[2], b), classify4(bl[3], gr[3], rd[3], b));
    cv::v_store(materials + x, cv::v_pack_u(lo, hi));
  }
}
#endif  // CV_SIMD128

#ifdef DATETHIN_COLOUR_AVX2
// classify() on 8 pixels per instruction with AVX2, compiled for AVX2 in this function only (the
// rest of the build keeps its baseline) and run only when the CPU has it: the same single-
// precision operations in the same order as classify4 and classify(), no FMA (nothing here is
// contracted), so the materials are bit for bit the same.
struct BandsAvx2 {
  __m256 strand_lo, strand_hi, strand_s, fruit_lo, fruit_hi, fruit_s, rachis_lo, rachis_hi,
      rachis_s, value_min, any_s;
};

// (Functions, not lambdas: a lambda does not take its enclosing function's target.)
#define DATETHIN_AVX2 [[gnu::always_inline, gnu::target("avx2")]] inline
DATETHIN_AVX2 __m256 ge(__m256 x, __m256 y) {
  return _mm256_cmp_ps(x, y, _CMP_GE_OQ);
}
DATETHIN_AVX2 __m256 le(__m256 x, __m256 y) {
  return _mm256_cmp_ps(x, y, _CMP_LE_OQ);
}
DATETHIN_AVX2 __m256 lt(__m256 x, __m256 y) {
  return _mm256_cmp_ps(x, y, _CMP_LT_OQ);
}
DATETHIN_AVX2 __m256 select(__m256 mask, __m256 x, __m256 y) {
  return _mm256_blendv_ps(y, x, mask);
}

DATETHIN_AVX2 __m256i classify8(__m256 bl, __m256 gr, __m256 rd, const BandsAvx2& b) {
  const __m256 zero = _mm256_setzero_ps();
  const __m256 red_max = _mm256_and_ps(ge(rd, gr), ge(rd, bl));
  const __m256 green_max = select(red_max, zero, ge(gr, bl));
  const __m256 hued = _mm256_or_ps(_mm256_and_ps(red_max, ge(gr, bl)), green_max);
  const __m256 mx = _mm256_max_ps(rd, _mm256_max_ps(gr, bl));
  const __m256 mn = select(red_max, bl, _mm256_min_ps(rd, bl));
  const __m256 d = _mm256_sub_ps(mx, mn);
  const __m256 pass =
      _mm256_and_ps(_mm256_and_ps(hued, ge(mx, b.value_min)), ge(d, _mm256_mul_ps(b.any_s, mx)));
  if (_mm256_movemask_ps(pass) == 0) return _mm256_setzero_si256();  // sky, haze: no division
  const __m256 sixty = _mm256_set1_ps(60.0F);
  const __m256 h_red = _mm256_div_ps(_mm256_mul_ps(sixty, _mm256_sub_ps(gr, bl)), d);
  const __m256 h_green = _mm256_mul_ps(
      sixty, _mm256_add_ps(_mm256_set1_ps(2.0F), _mm256_div_ps(_mm256_sub_ps(bl, rd), d)));
  const __m256 h = select(red_max, h_red, h_green);
  const __m256 s = _mm256_div_ps(d, mx);
  const __m256 is_strand =
      _mm256_and_ps(_mm256_and_ps(ge(h, b.strand_lo), le(h, b.strand_hi)), ge(s, b.strand_s));
  const __m256 is_fruit =
      _mm256_and_ps(_mm256_and_ps(ge(h, b.fruit_lo), le(h, b.fruit_hi)), ge(s, b.fruit_s));
  const __m256 is_rachis =
      _mm256_and_ps(_mm256_and_ps(ge(h, b.rachis_lo), lt(h, b.rachis_hi)), ge(s, b.rachis_s));
  const __m256 code = select(
      is_strand, _mm256_set1_ps(strand),
      select(is_fruit, _mm256_set1_ps(fruit), select(is_rachis, _mm256_set1_ps(rachis), zero)));
  return _mm256_cvttps_epi32(select(pass, code, zero));
}

// Bytes 0-7 and 8-15 of one channel as two vectors of 8 floats.
DATETHIN_AVX2 void to_float8(__m128i v, __m256& lo, __m256& hi) {
  lo = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v));
  hi = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_srli_si128(v, 8)));
}

[[gnu::target("avx2")]] void classify_run_avx2(const std::uint8_t* bgr, std::uint8_t* materials,
                                               int count, const Bands& bands) {
  const BandsAvx2 b{_mm256_set1_ps(bands.strand_lo), _mm256_set1_ps(bands.strand_hi),
                    _mm256_set1_ps(bands.strand_s),  _mm256_set1_ps(bands.fruit_lo),
                    _mm256_set1_ps(bands.fruit_hi),  _mm256_set1_ps(bands.fruit_s),
                    _mm256_set1_ps(bands.rachis_lo), _mm256_set1_ps(bands.rachis_hi),
                    _mm256_set1_ps(bands.rachis_s),  _mm256_set1_ps(bands.value_min),
                    _mm256_set1_ps(bands.any_s)};
  for (int x = 0; x < count; x += 16, bgr += 48) {
    cv::v_uint8x16 bl8;
    cv::v_uint8x16 gr8;
    cv::v_uint8x16 rd8;
    cv::v_load_deinterleave(bgr, bl8, gr8, rd8);
    __m256 bl[2];
    __m256 gr[2];
    __m256 rd[2];
    to_float8(bl8.val, bl[0], bl[1]);
    to_float8(gr8.val, gr[0], gr[1]);
    to_float8(rd8.val, rd[0], rd[1]);
    const __m256i first = classify8(bl[0], gr[0], rd[0], b);
    const __m256i second = classify8(bl[1], gr[1], rd[1], b);
    // packs works within each 128-bit lane: [first 0-3, second 0-3 | first 4-7, second 4-7];
    // the permute puts first 0-7 in the low lane and second 0-7 in the high one.
    const __m256i words = _mm256_permute4x64_epi64(_mm256_packs_epi32(first, second), 0xD8);
    const __m128i bytes =
        _mm_packus_epi16(_mm256_castsi256_si128(words), _mm256_extracti128_si256(words, 1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(materials + x), bytes);
  }
}
#undef DATETHIN_AVX2
#endif  // DATETHIN_COLOUR_AVX2

using RunKernel = void (*)(const std::uint8_t*, std::uint8_t*, int,
                           const Bands&);  // count: a multiple of 16

struct Kernel {
  RunKernel run;
  const char* name;
};

// Chosen once. DATETHIN_CPU_DISABLE=AVX2 forces the 128-bit kernel, as OPENCV_CPU_DISABLE does
// for OpenCV's own: the tests run the segmentation references through both.
Kernel choose_kernel() {
#if CV_SIMD128
#ifdef DATETHIN_COLOUR_AVX2
  const char* disabled = std::getenv("DATETHIN_CPU_DISABLE");
  if (__builtin_cpu_supports("avx2") &&
      (disabled == nullptr || std::strstr(disabled, "AVX2") == nullptr)) {
    return {classify_run_avx2, "avx2"};
  }
#endif
  return {classify_run_sse, "sse2"};
#else
  return {nullptr, "scalar"};
#endif
}

const Kernel& kernel() {
  static const Kernel chosen = choose_kernel();
  return chosen;
}

}  // namespace

void classify_row(const std::uint8_t* bgr, std::uint8_t* materials, int count, const Bands& b) {
  const Kernel& k = kernel();
  const int vector_count = k.run != nullptr ? count / 16 * 16 : 0;
  if (vector_count > 0) k.run(bgr, materials, vector_count, b);
  for (int x = vector_count; x < count; ++x)
    materials[x] = classify(bgr[3 * x], bgr[3 * x + 1], bgr[3 * x + 2], b);
}

}  // namespace colour

const char* colour_kernel_name() {
  return colour::kernel().name;
}

}  // namespace datethin::vision
