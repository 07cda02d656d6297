#pragma once
// Small dense products for MLP training and the float16 forward pass, hand-blocked for AVX2/FMA
// (private to the library).
//
//   C(m, n) = init(n) + sum_k A(m, k) * B(k, n)      m < M, n < N, k < K
//
// A is column-major with leading dimension lda (a column's M floats are contiguous: they are loaded
// as vectors); B is read one element at a time (broadcast) at B[k * b_k + n * b_n], so any layout
// of B works, transposed included; C is column-major with leading dimension ldc. M must be a
// multiple of 8 (the callers pad the batch). The register tile is 32 x 3 (12 accumulators), with
// 16 x 6 and 8 x 12 tiles for M remainders, so every FMA has an independent accumulator in flight.
// The summation order is fixed (k ascending per element), so results do not depend on the
// buffers' addresses.
//
// The kernels are compiled apart (simd_kernels.cpp), the library's one translation unit built with
// AVX2/FMA/F16C: they take raw pointers, no Eigen type, so the instruction set stays inside them
// and the rest of the library, and every program that links it, is built for the baseline ISA.
#include <cstddef>
#include <cstdint>

namespace datethin::learning::kernels {

enum class Epilogue {
  store,     ///< C = acc
  relu,      ///< C = max(acc, 0)
  mask_pos,  ///< C = mask(m, n) > 0 ? acc : 0 (ReLU derivative; mask has C's layout)
};

struct Product {
  int M = 0, N = 0, K = 0;
  const float* A = nullptr;
  int lda = 0;
  const float* B = nullptr;
  int b_k = 0, b_n = 0;
  float* C = nullptr;
  int ldc = 0;
  const float* init = nullptr;  ///< per column n (e.g. the bias), or null for zero
  const float* mask = nullptr;  ///< for Epilogue::mask_pos
};

/// C = the product of `p` with epilogue `e` (see the file comment).
void multiply(Epilogue e, const Product& p);

/// out (cols x rows, column-major) = in (rows x cols, column-major) transposed.
void transpose(const float* in, int rows, int cols, float* out);

/// True when `multiply` covers M completely.
[[nodiscard]] inline bool supports_rows(int M) {
  return M > 0 && M % 8 == 0;
}

/// One Adam step over n parameters in one pass (three passes read the 1.3 MB arrays of a
/// 21 x 128 network seven times instead of four):
///   m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2;  w -= lr (m c1) / (sqrt(v c2) + eps)
/// with c1, c2 the bias corrections. The vector and scalar paths do the same single-precision
/// operations in the same order, so every element gets the same bits either way.
struct AdamStep {
  float b1 = 0, b2 = 0, c1 = 0, c2 = 0, lr = 0, eps = 0;
};

void adam_update(const AdamStep& a, std::size_t n, const float* g, float* m, float* v, float* w);

/// float -> IEEE half (round to nearest even).
[[nodiscard]] std::uint16_t to_half(float v);

/// One layer of the float16 network: out[0 .. padded_outputs) = b + W x over the inputs listed in
/// `active` (the others are zero), W column-major float16 with leading dimension ld, optional
/// ReLU. Only the listed inputs are read: adding 0 * w leaves every float sum as it was.
void half_layer(const std::uint16_t* w, std::size_t ld, int padded_outputs, const float* b,
                const float* x, const int* active, int count, float* out, bool relu);

}  // namespace datethin::learning::kernels
