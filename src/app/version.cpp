#include "app/version.hpp"

#if ARFLUID_HAVE_CUDA
#include "cuda/device_info.hpp"
#endif

namespace arfluid::app {

std::string version_string() {
  std::string s = "arfluid " ARFLUID_VERSION " (" ARFLUID_BUILD_TYPE ")\n";
#if ARFLUID_HAVE_CUDA
  s += "backends: cpu, cuda (built); " + cuda::describe(cuda::cuda_devices());
#else
  s += "backends: cpu (built without CUDA)";
#endif
  return s;
}

}  // namespace arfluid::app
