// Programmatic dependent launch (compute capability 9.0): a kernel launched
// with launch_pass(programmatic = true, ...) may be scheduled while the
// kernel before it in the stream still runs its last blocks, once each of
// that kernel's blocks has called begin_pass(); its own threads then wait in
// begin_pass() until that kernel has completed and its writes are visible.
// The solver's one-thread kernels between its passes (the totals' folds) are
// launched this way, so that each is waiting on an SM when the pass before
// it ends instead of being launched after it (at 1 M particles 0.007 ms a
// substep; the passes themselves launched so lost, profiling/cuda.md,
// session 23). A kernel launched so must call begin_pass() before it touches
// memory; the kernel before it calls it too if it is to let the next one be
// scheduled early (one that does not lets it start at its end, as CUB's and
// the sort's kernels do). In a kernel launched the ordinary way the wait
// returns at once. The instructions exist from compute capability 9.0 on,
// and only in code compiled for it: programmatic_launch_available()
// (clavet2005.hpp) asks the kernels themselves.
#pragma once

#include <utility>

#include <cuda_runtime.h>

#include "cuda/cuda_check.hpp"

namespace arfluid::cuda {

// At the top of a kernel: let the next kernel, if launched programmatically,
// be scheduled; then wait for the kernel before this one, if this one was.
__device__ __forceinline__ void begin_pass() {
#if defined(__CUDA_ARCH__) && __CUDA_ARCH__ >= 900
  asm volatile("griddepcontrol.launch_dependents;" ::: "memory");
  asm volatile("griddepcontrol.wait;" ::: "memory");
#endif
}

// kernel<<<blocks, threads, 0, stream>>>(args...), with programmatic stream
// serialisation where `programmatic`; the launch checked.
template <class... Params, class... Args>
void launch_pass(bool programmatic, void (*kernel)(Params...), int blocks, int threads, cudaStream_t stream,
                 Args&&... args) {
  cudaLaunchConfig_t config{};
  config.gridDim = dim3(static_cast<unsigned>(blocks));
  config.blockDim = dim3(static_cast<unsigned>(threads));
  config.stream = stream;
  cudaLaunchAttribute attribute{};
  attribute.id = cudaLaunchAttributeProgrammaticStreamSerialization;
  attribute.val.programmaticStreamSerializationAllowed = 1;
  config.attrs = &attribute;
  config.numAttrs = programmatic ? 1 : 0;
  ARFLUID_CUDA_CHECK(cudaLaunchKernelEx(&config, kernel, std::forward<Args>(args)...));
}

}  // namespace arfluid::cuda
