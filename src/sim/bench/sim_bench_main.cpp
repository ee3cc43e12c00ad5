// `arfluid_sim_bench [seconds] [count...]`: the `arfluid bench sim` table for
// builds without the app (core-only GPU machines). Defaults: 3 s, 1000 10000 100000.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "sim/bench_scene.hpp"

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 3.0;
  std::vector<size_t> counts;
  for (int i = 2; i < argc; ++i) counts.push_back(static_cast<size_t>(std::atoll(argv[i])));
  if (counts.empty()) counts = {1000, 10000, 100000};
  if (!(seconds > 0)) {
    std::fprintf(stderr, "arfluid_sim_bench: seconds must be positive\n");
    return 2;
  }
  arfluid::sim::print_bench_header(stdout);
  for (size_t n : counts) arfluid::sim::print_bench_row(stdout, arfluid::sim::bench_substeps(n, seconds));
  return 0;
}
