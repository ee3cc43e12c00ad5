// What machine a benchmark ran on, for the line every benchmark prints (the
// CPU model from /proc/cpuinfo and the 1-minute load average), and what the
// whole process used: CPU time over all threads (ours and a driver's) and page
// faults, which a loaded machine inflates far less than wall time.
#pragma once

#include <sys/resource.h>
#include <time.h>

#include <cstdint>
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

// CPU time of the whole process so far, all threads, in ns.
inline std::int64_t process_cpu_ns() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

// Page faults (minor and major) of the whole process so far.
inline std::int64_t process_page_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt + u.ru_majflt;
}

}  // namespace arfluid
