// The CUDA benchmarks' command line, `NAME [seconds] [particle counts...]`,
// and their device check, one rule for arfluid_cuda_sim_bench and
// arfluid_cuda_mesh_bench: prints "bench LABEL: <devices>"; exits 2 with one
// line on stderr for a non-positive time or when no CUDA device is present.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cuda/device_info.hpp"

namespace arfluid::cuda {

struct BenchArgs {
  double seconds = 0;
  std::vector<size_t> counts;
};

inline BenchArgs bench_args_or_exit(int argc, char** argv, const char* name, const char* label,
                                    double default_seconds) {
  BenchArgs a;
  a.seconds = argc > 1 ? std::atof(argv[1]) : default_seconds;
  for (int i = 2; i < argc; ++i) a.counts.push_back(static_cast<size_t>(std::atoll(argv[i])));
  if (a.counts.empty()) a.counts = {100000, 1000000};
  if (!(a.seconds > 0)) {
    std::fprintf(stderr, "%s: seconds must be positive\n", name);
    std::exit(2);
  }
  const Devices devices = cuda_devices();
  std::printf("bench %s: %s\n", label, describe(devices).c_str());
  if (devices.devices.empty()) {
    std::fprintf(stderr, "%s: no CUDA device (%s)\n", name, devices.why_none.c_str());
    std::exit(2);
  }
  return a;
}

}  // namespace arfluid::cuda
