// What machine a benchmark ran on, for the line every benchmark prints:
// the CPU model from /proc/cpuinfo and the 1-minute load average.
#pragma once

#include <fstream>
#include <string>

namespace arfluid {

inline std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    const auto colon = line.find(':');
    if (line.rfind("model name", 0) == 0 && colon != std::string::npos) return line.substr(colon + 2);
  }
  return "unknown CPU";
}

// The 1-minute load average, or -1 where /proc/loadavg cannot be read.
inline double load_average() {
  double one_minute = -1;
  std::ifstream("/proc/loadavg") >> one_minute;
  return one_minute;
}

}  // namespace arfluid
