#include "cuda/device_info.hpp"

#include <cuda_runtime_api.h>

#include "cuda/cuda_check.hpp"

namespace arfluid::cuda {

Devices cuda_devices() {
  Devices d;
  cudaRuntimeGetVersion(&d.runtime_version);
  if (cudaDriverGetVersion(&d.driver_version) != cudaSuccess) d.driver_version = 0;
  int count = 0;
  const cudaError_t status = cudaGetDeviceCount(&count);
  if (status != cudaSuccess) {
    d.why_none = cudaGetErrorString(status);
    cudaGetLastError();  // clear the sticky-free error so later calls start clean
    return d;
  }
  for (int i = 0; i < count; ++i) {
    cudaDeviceProp p{};
    ARFLUID_CUDA_CHECK(cudaGetDeviceProperties(&p, i));
    d.devices.push_back(DeviceInfo{i, p.name, p.major, p.minor, p.totalGlobalMem, p.multiProcessorCount});
  }
  if (d.devices.empty()) d.why_none = "no CUDA device";
  return d;
}

std::string describe(const Devices& d) {
  const std::string runtime = std::to_string(d.runtime_version / 1000) + "." + std::to_string(d.runtime_version % 1000 / 10);
  if (d.devices.empty()) return "CUDA " + runtime + " runtime, no usable device (" + d.why_none + ")";
  std::string s = "CUDA " + runtime + " runtime, " + std::to_string(d.devices.size()) + " device(s):";
  for (const DeviceInfo& i : d.devices) {
    s += " [" + std::to_string(i.index) + "] " + i.name + " sm_" + std::to_string(i.sm_major) + std::to_string(i.sm_minor) +
         " " + std::to_string(i.global_memory_bytes >> 30) + " GiB";
  }
  return s;
}

}  // namespace arfluid::cuda
