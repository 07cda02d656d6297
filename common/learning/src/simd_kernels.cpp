// The library's vector kernels (dense_kernels.hpp), the one translation unit of datethin::learning
// built with AVX2/FMA/F16C. Without them (another compiler, -DDATETHIN_LEARNING_AVX2=OFF) the
// portable paths do the same operations in the same order.
#include "dense_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__AVX2__) && defined(__FMA__) && defined(__F16C__)
#include <immintrin.h>
#define DATETHIN_LEARNING_KERNELS 1
#else
#define DATETHIN_LEARNING_KERNELS 0
#endif

namespace datethin::learning::kernels {
namespace {

#if DATETHIN_LEARNING_KERNELS

template <int MV, int NR, Epilogue E>
inline void tile(const Product& p, int m0, int n0) {
  __m256 acc[MV][NR];
#pragma GCC unroll 12
  for (int n = 0; n < NR; ++n) {
    const __m256 start =
        p.init != nullptr ? _mm256_broadcast_ss(p.init + n0 + n) : _mm256_setzero_ps();
#pragma GCC unroll 4
    for (int v = 0; v < MV; ++v) acc[v][n] = start;
  }
  const float* a = p.A + m0;
  const float* b = p.B + static_cast<std::ptrdiff_t>(n0) * p.b_n;
  for (int k = 0; k < p.K; ++k) {
    __m256 av[MV];
#pragma GCC unroll 4
    for (int v = 0; v < MV; ++v) av[v] = _mm256_loadu_ps(a + 8 * v);
#pragma GCC unroll 12
    for (int n = 0; n < NR; ++n) {
      const __m256 bn = _mm256_broadcast_ss(b + static_cast<std::ptrdiff_t>(n) * p.b_n);
#pragma GCC unroll 4
      for (int v = 0; v < MV; ++v) acc[v][n] = _mm256_fmadd_ps(av[v], bn, acc[v][n]);
    }
    a += p.lda;
    b += p.b_k;
  }
#pragma GCC unroll 12
  for (int n = 0; n < NR; ++n) {
    float* c = p.C + static_cast<std::ptrdiff_t>(n0 + n) * p.ldc + m0;
#pragma GCC unroll 4
    for (int v = 0; v < MV; ++v) {
      __m256 r = acc[v][n];
      if constexpr (E == Epilogue::relu) r = _mm256_max_ps(r, _mm256_setzero_ps());
      if constexpr (E == Epilogue::mask_pos) {
        const __m256 m =
            _mm256_loadu_ps(p.mask + static_cast<std::ptrdiff_t>(n0 + n) * p.ldc + m0 + 8 * v);
        r = _mm256_and_ps(r, _mm256_cmp_ps(m, _mm256_setzero_ps(), _CMP_GT_OQ));
      }
      _mm256_storeu_ps(c + 8 * v, r);
    }
  }
}

/// Columns [n0, N) in tiles of NR, the remainder in one narrower tile.
template <int MV, int NR, Epilogue E>
inline void row_block(const Product& p, int m0) {
  int n = 0;
  for (; n + NR <= p.N; n += NR) tile<MV, NR, E>(p, m0, n);
  const int rest = p.N - n;
  if constexpr (NR > 1) {
    if (rest > 0) {
      // A narrower tile for the last columns (rest < NR).
      switch (rest) {
        case 1:
          tile<MV, 1, E>(p, m0, n);
          break;
        case 2:
          if constexpr (NR > 2) tile<MV, 2, E>(p, m0, n);
          break;
        case 3:
          if constexpr (NR > 3) tile<MV, 3, E>(p, m0, n);
          break;
        case 4:
          if constexpr (NR > 4) tile<MV, 4, E>(p, m0, n);
          break;
        case 5:
          if constexpr (NR > 5) tile<MV, 5, E>(p, m0, n);
          break;
        default:
          for (; n < p.N; ++n) tile<MV, 1, E>(p, m0, n);
          break;
      }
    }
  }
}

template <Epilogue E>
void multiply_with(const Product& p) {
  int m = 0;
  for (; m + 32 <= p.M; m += 32) row_block<4, 3, E>(p, m);
  if (m + 16 <= p.M) {
    row_block<2, 6, E>(p, m);
    m += 16;
  }
  if (m + 8 <= p.M) row_block<1, 12, E>(p, m);
}

#else  // portable fallback, same summation order

template <Epilogue E>
void multiply_with(const Product& p) {
  for (int n = 0; n < p.N; ++n) {
    for (int m = 0; m < p.M; ++m) {
      float acc = p.init != nullptr ? p.init[n] : 0.0F;
      for (int k = 0; k < p.K; ++k)
        acc += p.A[m + static_cast<std::ptrdiff_t>(k) * p.lda] *
               p.B[static_cast<std::ptrdiff_t>(k) * p.b_k + static_cast<std::ptrdiff_t>(n) * p.b_n];
      if constexpr (E == Epilogue::relu) acc = std::max(acc, 0.0F);
      if constexpr (E == Epilogue::mask_pos)
        acc = p.mask[m + static_cast<std::ptrdiff_t>(n) * p.ldc] > 0.0F ? acc : 0.0F;
      p.C[m + static_cast<std::ptrdiff_t>(n) * p.ldc] = acc;
    }
  }
}

#endif

#if !DATETHIN_LEARNING_KERNELS
float from_half(std::uint16_t bits) {
  _Float16 h;
  std::memcpy(&h, &bits, sizeof bits);
  return static_cast<float>(h);
}
#endif

#if DATETHIN_LEARNING_KERNELS
/// y[0 .. 8V) = b + W x for one block of 8V rows (column-major, leading dimension ld), optional
/// ReLU. Only the inputs listed in `active` are read: the others are zero (ReLU), and adding 0 * w
/// leaves every float sum as it was, so skipping them changes no bit of the result.
template <int V>
inline void block(const std::uint16_t* w, std::size_t ld, const float* b, const float* x,
                  const int* active, int count, float* y, bool relu) {
  __m256 acc[V];
#pragma GCC unroll 8
  for (int v = 0; v < V; ++v) acc[v] = _mm256_load_ps(b + 8 * v);
  for (int k = 0; k < count; ++k) {
    const int i = active[k];
    const __m256 xi = _mm256_broadcast_ss(x + i);
    const std::uint16_t* col = w + static_cast<std::size_t>(i) * ld;
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) {
      const __m256 wv =
          _mm256_cvtph_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(col + 8 * v)));
      acc[v] = _mm256_fmadd_ps(wv, xi, acc[v]);
    }
  }
#pragma GCC unroll 8
  for (int v = 0; v < V; ++v)
    _mm256_store_ps(y + 8 * v, relu ? _mm256_max_ps(acc[v], _mm256_setzero_ps()) : acc[v]);
}
#endif

}  // namespace

void multiply(Epilogue e, const Product& p) {
  switch (e) {
    case Epilogue::store:
      return multiply_with<Epilogue::store>(p);
    case Epilogue::relu:
      return multiply_with<Epilogue::relu>(p);
    case Epilogue::mask_pos:
      return multiply_with<Epilogue::mask_pos>(p);
  }
}

void transpose(const float* in, int rows, int cols, float* out) {
  int r = 0;
#if DATETHIN_LEARNING_KERNELS
  for (; r + 8 <= rows; r += 8) {
    int c = 0;
    for (; c + 8 <= cols; c += 8) {
      // 8 x 8 block: load 8 input columns (8 rows each), shuffle, store 8 output columns.
      __m256 v[8];
      for (int k = 0; k < 8; ++k)
        v[k] = _mm256_loadu_ps(in + r + static_cast<std::ptrdiff_t>(c + k) * rows);
      const __m256 t0 = _mm256_unpacklo_ps(v[0], v[1]), t1 = _mm256_unpackhi_ps(v[0], v[1]);
      const __m256 t2 = _mm256_unpacklo_ps(v[2], v[3]), t3 = _mm256_unpackhi_ps(v[2], v[3]);
      const __m256 t4 = _mm256_unpacklo_ps(v[4], v[5]), t5 = _mm256_unpackhi_ps(v[4], v[5]);
      const __m256 t6 = _mm256_unpacklo_ps(v[6], v[7]), t7 = _mm256_unpackhi_ps(v[6], v[7]);
      const __m256 s0 = _mm256_shuffle_ps(t0, t2, 0x44), s1 = _mm256_shuffle_ps(t0, t2, 0xEE);
      const __m256 s2 = _mm256_shuffle_ps(t1, t3, 0x44), s3 = _mm256_shuffle_ps(t1, t3, 0xEE);
      const __m256 s4 = _mm256_shuffle_ps(t4, t6, 0x44), s5 = _mm256_shuffle_ps(t4, t6, 0xEE);
      const __m256 s6 = _mm256_shuffle_ps(t5, t7, 0x44), s7 = _mm256_shuffle_ps(t5, t7, 0xEE);
      const __m256 o[8] = {
          _mm256_permute2f128_ps(s0, s4, 0x20), _mm256_permute2f128_ps(s1, s5, 0x20),
          _mm256_permute2f128_ps(s2, s6, 0x20), _mm256_permute2f128_ps(s3, s7, 0x20),
          _mm256_permute2f128_ps(s0, s4, 0x31), _mm256_permute2f128_ps(s1, s5, 0x31),
          _mm256_permute2f128_ps(s2, s6, 0x31), _mm256_permute2f128_ps(s3, s7, 0x31)};
      for (int k = 0; k < 8; ++k)
        _mm256_storeu_ps(out + c + static_cast<std::ptrdiff_t>(r + k) * cols, o[k]);
    }
    for (; c < cols; ++c)
      for (int k = 0; k < 8; ++k)
        out[c + static_cast<std::ptrdiff_t>(r + k) * cols] =
            in[r + k + static_cast<std::ptrdiff_t>(c) * rows];
  }
#endif
  for (; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      out[c + static_cast<std::ptrdiff_t>(r) * cols] =
          in[r + static_cast<std::ptrdiff_t>(c) * rows];
}

void adam_update(const AdamStep& a, std::size_t n, const float* g, float* m, float* v, float* w) {
  const float one_minus_b1 = 1.0F - a.b1;
  const float one_minus_b2 = 1.0F - a.b2;
  std::size_t i = 0;
#if DATETHIN_LEARNING_KERNELS
  const __m256 b1 = _mm256_set1_ps(a.b1), b2 = _mm256_set1_ps(a.b2),
               nb1 = _mm256_set1_ps(one_minus_b1), nb2 = _mm256_set1_ps(one_minus_b2),
               c1 = _mm256_set1_ps(a.c1), c2 = _mm256_set1_ps(a.c2), lr = _mm256_set1_ps(a.lr),
               eps = _mm256_set1_ps(a.eps);
  for (; i + 8 <= n; i += 8) {
    const __m256 gi = _mm256_loadu_ps(g + i);
    const __m256 mi =
        _mm256_add_ps(_mm256_mul_ps(b1, _mm256_loadu_ps(m + i)), _mm256_mul_ps(nb1, gi));
    const __m256 vi = _mm256_add_ps(_mm256_mul_ps(b2, _mm256_loadu_ps(v + i)),
                                    _mm256_mul_ps(nb2, _mm256_mul_ps(gi, gi)));
    _mm256_storeu_ps(m + i, mi);
    _mm256_storeu_ps(v + i, vi);
    const __m256 step = _mm256_div_ps(_mm256_mul_ps(lr, _mm256_mul_ps(mi, c1)),
                                      _mm256_add_ps(_mm256_sqrt_ps(_mm256_mul_ps(vi, c2)), eps));
    _mm256_storeu_ps(w + i, _mm256_sub_ps(_mm256_loadu_ps(w + i), step));
  }
#endif
  for (; i < n; ++i) {
    m[i] = a.b1 * m[i] + one_minus_b1 * g[i];
    v[i] = a.b2 * v[i] + one_minus_b2 * (g[i] * g[i]);
    w[i] -= (a.lr * (m[i] * a.c1)) / (std::sqrt(v[i] * a.c2) + a.eps);
  }
}

std::uint16_t to_half(float v) {
#if DATETHIN_LEARNING_KERNELS
  return static_cast<std::uint16_t>(_cvtss_sh(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
#else
  const _Float16 h = static_cast<_Float16>(v);
  std::uint16_t bits = 0;
  std::memcpy(&bits, &h, sizeof bits);
  return bits;
#endif
}

void half_layer(const std::uint16_t* w, std::size_t ld, int padded_outputs, const float* b,
                const float* in, const int* active, int count, float* out, bool relu) {
#if DATETHIN_LEARNING_KERNELS
  int o = 0;
  for (; o + 64 <= padded_outputs; o += 64)
    block<8>(w + o, ld, b + o, in, active, count, out + o, relu);
  for (; o + 32 <= padded_outputs; o += 32)
    block<4>(w + o, ld, b + o, in, active, count, out + o, relu);
  for (; o + 8 <= padded_outputs; o += 8)
    block<1>(w + o, ld, b + o, in, active, count, out + o, relu);
#else
  for (int o = 0; o < padded_outputs; ++o) {
    float acc = b[o];
    for (int k = 0; k < count; ++k) {
      const auto i = static_cast<std::size_t>(active[k]);
      acc = std::fma(from_half(w[static_cast<std::size_t>(o) + i * ld]), in[i],
                     acc);  // as the vector path
    }
    out[o] = relu ? std::max(acc, 0.0F) : acc;
  }
#endif
}

}  // namespace datethin::learning::kernels
