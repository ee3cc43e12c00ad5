// How the live app shares a small machine's cores (measured in profiling/live.md).
//
// Four stage threads, the simulation's OpenMP team (LiveOptions::sim_threads,
// one by default) and the Vulkan driver's own threads share the cores. Mesa's
// lavapipe starts one rasteriser thread per core; on a machine of four cores or
// fewer those bursts preempt the fixed-rate simulation every frame. With one
// rasteriser thread the paper's tank keeps its steps on time. Call before the
// first Vulkan instance is made (before any thread starts); a value the user
// set is kept.
#pragma once

#include <cstdlib>
#include <thread>

namespace arfluid::live {

inline void apply_thread_budget() {
  if (std::getenv("LP_NUM_THREADS") == nullptr && std::thread::hardware_concurrency() <= 4) {
    ::setenv("LP_NUM_THREADS", "1", 0);
  }
}

}  // namespace arfluid::live
