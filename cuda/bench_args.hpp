// The CUDA benchmarks' command line, `NAME [--warmup S] [seconds] [particle counts...]`,
// and their device check, one rule for arfluid_cuda_sim_bench and
// arfluid_cuda_mesh_bench: prints "bench LABEL: <devices>"; exits 2 with one
// line on stderr for a non-positive time, a warm-up outside the bench's 0–max simulated
// seconds, or when no CUDA device is present.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "cuda/device_info.hpp"

namespace arfluid::cuda {

struct BenchArgs {
  double seconds = 0;
  double warmup = 0;  // simulated seconds before the timing (the sim bench's; `arfluid bench sim --warmup`)
  std::vector<size_t> counts;
};

// The --warmup a bench takes: its default and largest value (s); none (the surface bench) where max < 0.
struct WarmupRule {
  double fallback = 0, max = -1;
};

inline BenchArgs bench_args_or_exit(int argc, char** argv, const char* name, const char* label,
                                    double default_seconds, WarmupRule warmup = {}) {
  BenchArgs a;
  a.seconds = default_seconds;
  a.warmup = warmup.fallback;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--warmup") == 0) {
      if (warmup.max < 0) {
        std::fprintf(stderr, "%s: takes no --warmup\n", name);
        std::exit(2);
      }
      const char* text = i + 1 < argc ? argv[++i] : "";
      char* end = nullptr;
      a.warmup = std::strtod(text, &end);
      if (end == text || *end != '\0' || !(a.warmup >= 0 && a.warmup <= warmup.max)) {
        std::fprintf(stderr, "%s: --warmup must be 0 to %g simulated seconds\n", name, warmup.max);
        std::exit(2);
      }
    } else if (positional++ == 0) {
      a.seconds = std::atof(argv[i]);
    } else {
      a.counts.push_back(static_cast<size_t>(std::atoll(argv[i])));
    }
  }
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
