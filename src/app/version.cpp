#include "app/version.hpp"

namespace arfluid::app {

std::string version_string() {
  std::string s = "arfluid " ARFLUID_VERSION " (" ARFLUID_BUILD_TYPE ")";
#if ARFLUID_HAVE_CUDA
  s += ", CUDA backend built in";
#else
  s += ", CPU backend only";
#endif
  return s;
}

}  // namespace arfluid::app
