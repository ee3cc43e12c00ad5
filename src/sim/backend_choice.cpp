// Picking the solver backend for --backend (see backend_choice.hpp).
#include "sim/backend_choice.hpp"

#include "runtime/errors.hpp"
#include "sim/cpu_backend.hpp"

#if ARFLUID_HAVE_CUDA
#include "cuda/device_info.hpp"
#include "cuda/sim/cuda_backend.hpp"
#endif

namespace arfluid::sim {

namespace {

BackendPick cpu(std::string note = {}) { return {make_cpu_backend, "cpu", std::move(note)}; }

}  // namespace

bool cuda_backend_built() { return ARFLUID_HAVE_CUDA != 0; }

BackendPick pick_backend(const std::string& option, const SceneDesc& scene) {
  if (option != "cpu" && option != "cuda" && option != "auto") {
    throw InputError("--backend", "must be cpu, cuda or auto, got '" + option + "'");
  }
  if (option == "cpu") return cpu();
#if ARFLUID_HAVE_CUDA
  const cuda::Devices devices = cuda::cuda_devices();
  std::string why;
  if (devices.devices.empty()) {
    why = "no CUDA device (" + devices.why_none + ")";
  } else {
    why = cuda::sim::unsupported_reason(scene);
  }
  if (why.empty()) return {cuda::sim::make_cuda_backend, "cuda", ""};
  if (option == "cuda") throw InputError("--backend cuda", why);
  return cpu("--backend auto: " + why + "; using the CPU backend");
#else
  (void)scene;
  if (option == "cuda") throw InputError("--backend cuda", "no CUDA backend in this build");
  return cpu();
#endif
}

}  // namespace arfluid::sim
