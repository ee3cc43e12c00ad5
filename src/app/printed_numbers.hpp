// Numbers as the commands print them in their reports.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace arfluid::app {

// Shortest of %g: "0.5", "120", "1e+06".
inline std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Nanoseconds as milliseconds.
inline double ms(std::int64_t ns) { return static_cast<double>(ns) * 1e-6; }

}  // namespace arfluid::app
