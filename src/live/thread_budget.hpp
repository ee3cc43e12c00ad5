// How the live app shares a small machine's cores (measured in profiling/live.md).
//
// Four stage threads, the simulation's OpenMP team (LiveOptions::sim_threads,
// one by default) and the Vulkan driver's own threads share the cores.
//   - Mesa's lavapipe starts one rasteriser thread per core; on a machine of
//     four cores or fewer those bursts preempt the fixed-rate simulation every
//     frame: `apply_thread_budget()` (before the first Vulkan instance, before
//     any thread starts) asks for one, unless LP_NUM_THREADS is set.
//   - The simulation is the one stage with a deadline every 8 ms; the others
//     absorb a delay in their queues. `favour_simulation()` (after start) lowers
//     every other thread of the process by `kNiceStep` nice levels, which any
//     process may do to its own threads, so the scheduler runs the sim first
//     when the cores are contended.
#pragma once

#include <sys/resource.h>
#include <sys/types.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

namespace arfluid::live {

inline void apply_thread_budget() {
  if (std::getenv("LP_NUM_THREADS") == nullptr && std::thread::hardware_concurrency() <= 4) {
    ::setenv("LP_NUM_THREADS", "1", 0);
  }
}

inline constexpr int kNiceStep = 5;

// Every thread of this process but `sim_tid` gets kNiceStep more nice (threads
// made later by them inherit it). Best effort: a thread that has gone is skipped.
inline void favour_simulation(pid_t sim_tid) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    const pid_t tid = static_cast<pid_t>(std::stol(entry.path().filename().string()));
    if (tid == sim_tid) continue;
    errno = 0;
    const int nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(tid));
    if (errno == 0) ::setpriority(PRIO_PROCESS, static_cast<id_t>(tid), nice + kNiceStep);
  }
}

}  // namespace arfluid::live
