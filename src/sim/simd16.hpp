// Sixteen-lane pieces of the solver's pair loops for CPUs with AVX-512F
// (x86-64 with GCC or Clang; chosen at run time, `widest_lanes()`).
//
// A pair loop evaluates sixteen neighbours at once, but adds the terms into its
// four-lane sums (simd4.hpp) one quad after another, lanes 0-3 first: each lane
// of each sum gets the same terms in the same order as in the four-lane loop,
// and every operation is the same IEEE one per lane (no fused multiply-add,
// nothing reassociated), so the results are the same bits on any CPU.
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define ARFLUID_SIMD16 1

#include <cstddef>
#include <cstdint>

#include <immintrin.h>

#include "sim/simd4.hpp"

#define ARFLUID_AVX512 __attribute__((target("avx512f")))

// GCC 12 warns of its own intrinsics' undefined start values (GCC bug 105593)
// wherever they are inlined; the file that includes this one is the solver's.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

namespace arfluid::sim::simd16 {

// Four records at packed + 4 j[first + 4k] in 128-bit lane k (k = 0..3).
ARFLUID_AVX512 __attribute__((always_inline)) inline __m512 records_in_lanes(const float* packed, const uint32_t* j, int first) {
  __m512 v = _mm512_castps128_ps512(_mm_loadu_ps(packed + 4 * size_t{j[first]}));
  v = _mm512_insertf32x4(v, _mm_loadu_ps(packed + 4 * size_t{j[first + 4]}), 1);
  v = _mm512_insertf32x4(v, _mm_loadu_ps(packed + 4 * size_t{j[first + 8]}), 2);
  return _mm512_insertf32x4(v, _mm_loadu_ps(packed + 4 * size_t{j[first + 12]}), 3);
}

// The x, y, z, w of the sixteen records (four floats each) at packed + 4 j[l],
// lane l for j[l]: lane k of a, b, c, d holds the records of neighbours 4k,
// 4k + 1, 4k + 2, 4k + 3, then a 4×4 transpose in each 128-bit lane.
ARFLUID_AVX512 __attribute__((always_inline)) inline void gather_xyzw(const float* packed, const uint32_t* j, __m512& x, __m512& y, __m512& z,
                                       __m512& w) {
  const __m512 a = records_in_lanes(packed, j, 0), b = records_in_lanes(packed, j, 1);
  const __m512 c = records_in_lanes(packed, j, 2), d = records_in_lanes(packed, j, 3);
  const __m512 ab_lo = _mm512_unpacklo_ps(a, b), cd_lo = _mm512_unpacklo_ps(c, d);
  const __m512 ab_hi = _mm512_unpackhi_ps(a, b), cd_hi = _mm512_unpackhi_ps(c, d);
  x = _mm512_shuffle_ps(ab_lo, cd_lo, _MM_SHUFFLE(1, 0, 1, 0));
  y = _mm512_shuffle_ps(ab_lo, cd_lo, _MM_SHUFFLE(3, 2, 3, 2));
  z = _mm512_shuffle_ps(ab_hi, cd_hi, _MM_SHUFFLE(1, 0, 1, 0));
  w = _mm512_shuffle_ps(ab_hi, cd_hi, _MM_SHUFFLE(3, 2, 3, 2));
}

ARFLUID_AVX512 inline __m512 splat(float s) { return _mm512_set1_ps(s); }

// max(a, 0) as simd::max0: a > 0 ? a : +0 (also for −0 and NaN).
ARFLUID_AVX512 inline __m512 max0(__m512 a) {
  return _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(a, _mm512_setzero_ps(), _CMP_GT_OQ), a);
}

// sum += the four quads of v, lanes 0-3 first: the four-lane loop's order.
ARFLUID_AVX512 inline void add_quads(simd::f4& sum, __m512 v) {
  sum += _mm512_extractf32x4_ps(v, 0);
  sum += _mm512_extractf32x4_ps(v, 1);
  sum += _mm512_extractf32x4_ps(v, 2);
  sum += _mm512_extractf32x4_ps(v, 3);
}

// sum −= the same.
ARFLUID_AVX512 inline void subtract_quads(simd::f4& sum, __m512 v) {
  sum -= _mm512_extractf32x4_ps(v, 0);
  sum -= _mm512_extractf32x4_ps(v, 1);
  sum -= _mm512_extractf32x4_ps(v, 2);
  sum -= _mm512_extractf32x4_ps(v, 3);
}

}  // namespace arfluid::sim::simd16

#endif
