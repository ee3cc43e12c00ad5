// Four-lane float vectors for the solver's pair loops.
//
// GCC/Clang vector extensions: SSE on x86-64 (the baseline, no -march needed),
// plain per-lane code on targets without SIMD. Every operation is the IEEE one
// per lane and the compiler reassociates nothing, so a loop written with these
// gives the same bits as the same loop written lane by lane — for any thread
// count and instruction set. Lanes are summed in one fixed order (`sum_lanes`).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE__)
#include <immintrin.h>
#endif

namespace arfluid::sim::simd {

inline constexpr int kLanes = 4;

using f4 = float __attribute__((vector_size(16)));
using u4 = uint32_t __attribute__((vector_size(16)));

inline f4 splat(float s) { return f4{s, s, s, s}; }
inline u4 splat(uint32_t s) { return u4{s, s, s, s}; }

using mask4 = int32_t __attribute__((vector_size(16)));  // what comparisons give: lanes all ones or zero

inline f4 max0(f4 a) { return a > splat(0.0f) ? a : splat(0.0f); }
inline float sum_lanes(f4 a) { return (a[0] + a[1]) + (a[2] + a[3]); }

inline f4 sqrt(f4 a) {
#if defined(__SSE__)
  return _mm_sqrt_ps(a);
#else
  for (int l = 0; l < kLanes; ++l) a[l] = std::sqrt(a[l]);
  return a;
#endif
}

// Bit l set when lane l of a comparison is true.
inline int bits(mask4 m) {
#if defined(__SSE__)
  return _mm_movemask_ps(reinterpret_cast<__m128>(m));
#else
  int b = 0;
  for (int l = 0; l < kLanes; ++l) b |= (m[l] != 0) << l;
  return b;
#endif
}

// Unaligned loads and stores of four consecutive values.
inline f4 load(const float* p) {
  f4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline u4 load(const uint32_t* p) {
  u4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(float* p, f4 v) { std::memcpy(p, &v, sizeof v); }

// From records of four floats (x, y, z, w) at packed + 4 j[l]: the four
// fields of the four records, one load each and a 4×4 transpose.
inline void gather_xyzw(const float* packed, const uint32_t* j, f4& x, f4& y, f4& z, f4& w) {
#if defined(__SSE__)
  __m128 a = _mm_loadu_ps(packed + 4 * size_t{j[0]}), b = _mm_loadu_ps(packed + 4 * size_t{j[1]});
  __m128 c = _mm_loadu_ps(packed + 4 * size_t{j[2]}), d = _mm_loadu_ps(packed + 4 * size_t{j[3]});
  _MM_TRANSPOSE4_PS(a, b, c, d);
  x = a;
  y = b;
  z = c;
  w = d;
#else
  const float* r[kLanes] = {packed + 4 * size_t{j[0]}, packed + 4 * size_t{j[1]}, packed + 4 * size_t{j[2]}, packed + 4 * size_t{j[3]}};
  x = f4{r[0][0], r[1][0], r[2][0], r[3][0]};
  y = f4{r[0][1], r[1][1], r[2][1], r[3][1]};
  z = f4{r[0][2], r[1][2], r[2][2], r[3][2]};
  w = f4{r[0][3], r[1][3], r[2][3], r[3][3]};
#endif
}

// The same without the fourth floats (the transpose makes them anyway).
inline void gather_xyz(const float* packed, const uint32_t* j, f4& x, f4& y, f4& z) {
  f4 unused;
  gather_xyzw(packed, j, x, y, z, unused);
}

// From pairs of floats (a, b) at pairs + 2 j[l]: the a and b of the four pairs.
inline void gather_pair(const float* pairs, const uint32_t* j, f4& a, f4& b) {
  const float* r[kLanes] = {pairs + 2 * size_t{j[0]}, pairs + 2 * size_t{j[1]}, pairs + 2 * size_t{j[2]}, pairs + 2 * size_t{j[3]}};
  a = f4{r[0][0], r[1][0], r[2][0], r[3][0]};
  b = f4{r[0][1], r[1][1], r[2][1], r[3][1]};
}

}  // namespace arfluid::sim::simd
