// float3 arithmetic for the sim kernels (CUDA ships the type, not the operators).
// Host and device: the twins' tests call the same functions on the host.
#pragma once

#include <vector_functions.h>
#include <vector_types.h>

namespace arfluid::cuda::sim {

// A read through the read-only cache on the device, a plain load on the host.
template <class T>
__host__ __device__ inline T load(const T* p) {
#ifdef __CUDA_ARCH__
  return __ldg(p);
#else
  return *p;
#endif
}

__host__ __device__ inline float3 operator+(float3 a, float3 b) { return make_float3(a.x + b.x, a.y + b.y, a.z + b.z); }
__host__ __device__ inline float3 operator-(float3 a, float3 b) { return make_float3(a.x - b.x, a.y - b.y, a.z - b.z); }
__host__ __device__ inline float3 operator*(float s, float3 a) { return make_float3(s * a.x, s * a.y, s * a.z); }
__host__ __device__ inline float3& operator+=(float3& a, float3 b) { a = a + b; return a; }
__host__ __device__ inline float3& operator-=(float3& a, float3 b) { a = a - b; return a; }
__host__ __device__ inline float dot(float3 a, float3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
__host__ __device__ inline float3 cross(float3 a, float3 b) {
  return make_float3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
__host__ __device__ inline float norm(float3 a) { return sqrtf(dot(a, a)); }
// √x from the hardware approximation on the device (MUFU.SQRT, within 2 ulp;
// denormals flushed to zero, so 0 for them), without the scaling sqrtf wraps
// it in; the correctly rounded one on the host.
__host__ __device__ inline float approx_sqrt(float x) {
#ifdef __CUDA_ARCH__
  float root;
  asm("sqrt.approx.ftz.f32 %0, %1;" : "=f"(root) : "f"(x));
  return root;
#else
  return sqrtf(x);
#endif
}
__host__ __device__ inline float3 xyz(float4 a) { return make_float3(a.x, a.y, a.z); }
__host__ __device__ inline float4 record(float3 a) { return make_float4(a.x, a.y, a.z, 0.0f); }
__host__ __device__ inline float component(float3 a, int axis) { return axis == 0 ? a.x : axis == 1 ? a.y : a.z; }
__host__ __device__ inline float3 unit(int axis, float sign) {
  return make_float3(axis == 0 ? sign : 0.0f, axis == 1 ? sign : 0.0f, axis == 2 ? sign : 0.0f);
}

}  // namespace arfluid::cuda::sim
