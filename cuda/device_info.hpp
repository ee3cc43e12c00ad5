// Which CUDA devices this process can use, asked of the CUDA runtime.
//
// `cuda_devices()` never throws for "no GPU": a machine without a device or
// driver is a normal case (CI), reported in `Devices::why_none`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace arfluid::cuda {

struct DeviceInfo {
  int index = 0;
  std::string name;
  int sm_major = 0;
  int sm_minor = 0;
  std::size_t global_memory_bytes = 0;
  int multiprocessors = 0;
};

struct Devices {
  std::vector<DeviceInfo> devices;
  std::string why_none;  // CUDA's reason when `devices` is empty
  int runtime_version = 0;  // e.g. 13000
  int driver_version = 0;   // 0 when no driver
};

Devices cuda_devices();

// One line for `arfluid --version` and benchmark headers.
std::string describe(const Devices& d);

}  // namespace arfluid::cuda
