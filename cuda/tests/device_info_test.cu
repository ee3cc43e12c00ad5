// The CUDA runtime answers for this machine: on a GPU machine the device is
// listed and a kernel round-trips data; without one, the reason is reported
// (and the test says so on stdout rather than pretending to have run on a GPU).
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "cuda/cuda_check.hpp"
#include "cuda/device_info.hpp"

namespace {

__global__ void add_index(int* data, int n) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) data[i] += i;
}

TEST(CudaDeviceInfo, ListsDevicesOrSaysWhyNone) {
  const arfluid::cuda::Devices d = arfluid::cuda::cuda_devices();
  std::printf("%s\n", arfluid::cuda::describe(d).c_str());
  if (d.devices.empty()) {
    EXPECT_FALSE(d.why_none.empty());
  } else {
    EXPECT_TRUE(d.why_none.empty());
    EXPECT_GT(d.devices[0].global_memory_bytes, 0u);
    EXPECT_GE(d.devices[0].sm_major, 7);
  }
}

TEST(CudaDeviceInfo, KernelRoundTripOnDevice) {
  const arfluid::cuda::Devices d = arfluid::cuda::cuda_devices();
  if (d.devices.empty()) {
    std::printf("NO GPU: %s — the device half of this test did not run here\n", d.why_none.c_str());
    // Without a device a CUDA call must fail with a checked error, not crash.
    int* p = nullptr;
    EXPECT_THROW(ARFLUID_CUDA_CHECK(cudaMalloc(&p, 16)), arfluid::cuda::CudaError);
    return;
  }
  const int n = 1000;
  std::vector<int> host(n, 7);
  int* dev = nullptr;
  ARFLUID_CUDA_CHECK(cudaMalloc(&dev, n * sizeof(int)));
  ARFLUID_CUDA_CHECK(cudaMemcpy(dev, host.data(), n * sizeof(int), cudaMemcpyHostToDevice));
  add_index<<<(n + 255) / 256, 256>>>(dev, n);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
  ARFLUID_CUDA_CHECK(cudaMemcpy(host.data(), dev, n * sizeof(int), cudaMemcpyDeviceToHost));
  ARFLUID_CUDA_CHECK(cudaFree(dev));
  for (int i = 0; i < n; ++i) ASSERT_EQ(host[i], 7 + i);
}

}  // namespace
