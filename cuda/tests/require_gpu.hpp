// GPU tests skip, saying why, where the CUDA runtime finds no usable device
// (the development machine and CI have nvcc but no GPU).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "cuda/device_info.hpp"

namespace arfluid::cuda {

// Empty when a device is usable, else CUDA's reason.
inline std::string why_no_gpu() {
  const Devices d = cuda_devices();
  return d.devices.empty() ? d.why_none : "";
}

}  // namespace arfluid::cuda

#define REQUIRE_GPU()                                                                             \
  do {                                                                                            \
    const std::string why_ = ::arfluid::cuda::why_no_gpu();                                       \
    if (!why_.empty()) GTEST_SKIP() << "NO GPU: " << why_ << " — this GPU test did not run here"; \
  } while (0)
