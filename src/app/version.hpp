// What `arfluid --version` prints: version, build type, and the backends built in.
#pragma once

#include <string>

namespace arfluid::app {

std::string version_string();

}  // namespace arfluid::app
