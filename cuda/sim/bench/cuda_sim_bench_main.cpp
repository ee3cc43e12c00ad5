// `arfluid_cuda_sim_bench [seconds] [count...]`: the CUDA backend's throughput
// on the bench scene of `arfluid bench sim` (sim/bench_scene.hpp: a dam break
// of about `count` particles), timed with CUDA events on the backend's stream.
//
// After 0.1 s of simulated time, batches of solver substeps (each one grid
// sort and every pass) are timed between two events for about `seconds`; the
// median batch gives ms per substep. Whole scene steps (all their CFL
// substeps and the one wait for the step's totals) are timed the same way.
// Defaults: 3 s, 100000 1000000.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <cuda_runtime_api.h>

#include "cuda/cuda_check.hpp"
#include "cuda/device_info.hpp"
#include "cuda/sim/cuda_backend.hpp"
#include "sim/bench_scene.hpp"
#include "sim/simulation.hpp"

namespace {

using arfluid::sim::Simulation;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Milliseconds between two events around f(), on the stream.
template <class F>
double event_ms(cudaStream_t stream, F&& f) {
  cudaEvent_t start, stop;
  ARFLUID_CUDA_CHECK(cudaEventCreate(&start));
  ARFLUID_CUDA_CHECK(cudaEventCreate(&stop));
  ARFLUID_CUDA_CHECK(cudaEventRecord(start, stream));
  f();
  ARFLUID_CUDA_CHECK(cudaEventRecord(stop, stream));
  ARFLUID_CUDA_CHECK(cudaEventSynchronize(stop));
  float ms = 0;
  ARFLUID_CUDA_CHECK(cudaEventElapsedTime(&ms, start, stop));
  ARFLUID_CUDA_CHECK(cudaEventDestroy(start));
  ARFLUID_CUDA_CHECK(cudaEventDestroy(stop));
  return ms;
}

void bench(size_t count, double seconds) {
  const arfluid::sim::SceneDesc scene = arfluid::sim::bench_scene(count);
  Simulation sim(scene, "bench scene", arfluid::cuda::sim::make_cuda_backend);
  const cudaStream_t stream = dynamic_cast<const arfluid::cuda::sim::CudaBackend&>(sim.backend()).stream();
  const int warm_steps = static_cast<int>(std::ceil(0.1 * scene.rate));
  for (int k = 0; k < warm_steps; ++k) sim.step();
  const int substeps = sim.last_step().substeps;
  const float dt = static_cast<float>(1.0 / scene.rate / substeps);
  const double probe = event_ms(stream, [&] { sim.substep(dt); });
  const int per_batch = std::max(1, static_cast<int>(20.0 / std::max(probe, 1e-4)));
  std::vector<double> substep_ms, step_ms;
  const double budget_ms = 1e3 * seconds;
  double spent = 0;
  while (substep_ms.size() < 5 || spent < 0.5 * budget_ms) {
    const double ms = event_ms(stream, [&] {
      for (int k = 0; k < per_batch; ++k) sim.substep(dt);
    });
    substep_ms.push_back(ms / per_batch);
    spent += ms;
  }
  spent = 0;
  while (step_ms.size() < 5 || spent < 0.5 * budget_ms) {
    const double ms = event_ms(stream, [&] { sim.step(); });
    step_ms.push_back(ms);
    spent += ms;
  }
  const double ms = median(substep_ms);
  std::printf("%10zu %12.4f %12.1f %16.1f %10d %14.4f %15.1f %8zu\n", sim.particle_count(), ms, 1e3 / ms,
              1e-6 * static_cast<double>(sim.particle_count()) / (ms * 1e-3), sim.last_step().substeps, median(step_ms),
              1e3 / median(step_ms), substep_ms.size());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 3.0;
  std::vector<size_t> counts;
  for (int i = 2; i < argc; ++i) counts.push_back(static_cast<size_t>(std::atoll(argv[i])));
  if (counts.empty()) counts = {100000, 1000000};
  if (!(seconds > 0)) {
    std::fprintf(stderr, "arfluid_cuda_sim_bench: seconds must be positive\n");
    return 2;
  }
  const arfluid::cuda::Devices devices = arfluid::cuda::cuda_devices();
  std::printf("bench cuda sim: %s\n", arfluid::cuda::describe(devices).c_str());
  if (devices.devices.empty()) {
    std::fprintf(stderr, "arfluid_cuda_sim_bench: no CUDA device (%s)\n", devices.why_none.c_str());
    return 2;
  }
  std::printf("bench cuda sim: substep = one grid sort + every pass; CUDA events on the backend's stream; medians\n");
  std::printf("%10s %12s %12s %16s %10s %14s %15s %8s\n", "particles", "ms/substep", "substeps/s", "M particle-sub/s",
              "sub/scene", "ms/scene-step", "scene steps/s", "batches");
  try {
    for (size_t n : counts) bench(n, seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arfluid_cuda_sim_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
