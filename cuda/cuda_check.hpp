// Checked CUDA runtime calls.
//
// Every CUDA call in arfluid goes through ARFLUID_CUDA_CHECK, which throws
// arfluid::cuda::CudaError naming the call, the file and line, and CUDA's own
// error string. Kernel launches are followed by ARFLUID_CUDA_CHECK(cudaGetLastError()).
#pragma once

#include <stdexcept>
#include <string>

#include <cuda_runtime_api.h>

namespace arfluid::cuda {

struct CudaError : std::runtime_error {
  CudaError(cudaError_t code, const char* call, const char* file, int line)
      : std::runtime_error(std::string("CUDA error ") + cudaGetErrorName(code) + " (" + cudaGetErrorString(code) +
                           ") in " + call + " at " + file + ":" + std::to_string(line)),
        code(code) {}
  cudaError_t code;
};

}  // namespace arfluid::cuda

#define ARFLUID_CUDA_CHECK(call)                                                         \
  do {                                                                                   \
    const cudaError_t arfluid_cuda_status_ = (call);                                     \
    if (arfluid_cuda_status_ != cudaSuccess)                                             \
      throw ::arfluid::cuda::CudaError(arfluid_cuda_status_, #call, __FILE__, __LINE__); \
  } while (0)
