// `arfluid_cuda_sim_bench [--warmup S] [seconds] [count...]`: the CUDA backend's throughput
// on the bench scene of `arfluid bench sim` (sim/bench_scene.hpp: a dam break
// of about `count` particles), timed with CUDA events on the backend's stream.
//
// After S (default 0.1) s of simulated time, batches of solver substeps (each one grid
// sort and every pass) are timed between two events for about `seconds`; the
// median batch gives ms per substep. Whole scene steps (all their CFL
// substeps and the one wait for the step's totals) are timed the same way.
// Defaults: 3 s, 100000 1000000.
//
// Beside the times: the pairs each substep evaluates (counted on the host on
// the state after the warm-up, with the CPU's grid in cells of h: candidates
// in the 27 cells, and those within h; the GPU's wide scenes search cells split
// along x, so fewer candidates than this count; 1 + 2 × relaxation_passes
// pair passes a substep), and a bandwidth roofline: the bytes a substep must move through
// device memory (the floor model in profiling/cuda.md, 300 B a particle) over
// the card's device-to-device copy rate, measured here first.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <cuda_runtime_api.h>

#include "cuda/bench_args.hpp"
#include "cuda/cuda_check.hpp"
#include "cuda/device_info.hpp"
#include "cuda/sim/clavet2005.hpp"
#include "cuda/sim/cuda_backend.hpp"
#include "sim/bench_scene.hpp"
#include "sim/neighbour_grid.hpp"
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

// Bytes a substep must move per particle (profiling/cuda.md, "The floor of one substep").
constexpr double kFloorBytesPerParticle = 300;

// Device-to-device copy rate (bytes read + written per second) over 1 GiB, median of 10.
double copy_rate() {
  const size_t bytes = size_t{1} << 30;
  void *a = nullptr, *b = nullptr;
  ARFLUID_CUDA_CHECK(cudaMalloc(&a, bytes));
  ARFLUID_CUDA_CHECK(cudaMalloc(&b, bytes));
  ARFLUID_CUDA_CHECK(cudaMemset(a, 1, bytes));
  std::vector<double> ms;
  for (int k = 0; k < 11; ++k) {
    const double t = event_ms(nullptr, [&] { ARFLUID_CUDA_CHECK(cudaMemcpyAsync(b, a, bytes, cudaMemcpyDeviceToDevice)); });
    if (k > 0) ms.push_back(t);
  }
  ARFLUID_CUDA_CHECK(cudaFree(a));
  ARFLUID_CUDA_CHECK(cudaFree(b));
  return 2.0 * static_cast<double>(bytes) / (median(ms) * 1e-3);
}

struct PairCounts {
  double candidates = 0, within_h = 0;  // per particle
};

// Candidates in the cells of h around each particle, and those within h (itself excluded).
PairCounts count_pairs(const Simulation& sim) {
  const auto x = sim.positions();
  const float h = sim.parameters().h;
  Eigen::Vector3f lo = x[0], hi = x[0];
  for (const Eigen::Vector3f& p : x) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  arfluid::sim::NeighbourGrid grid;
  grid.build(x, h, lo, hi);
  uint64_t candidates = 0, within = 0;
  const int n = static_cast<int>(x.size());
#pragma omp parallel for reduction(+ : candidates, within)
  for (int i = 0; i < n; ++i) {
    grid.for_each_near(x[i], h, [&](uint32_t j) {
      if (j == static_cast<uint32_t>(i)) return;
      ++candidates;
      within += (x[j] - x[i]).squaredNorm() < h * h;
    });
  }
  return {static_cast<double>(candidates) / n, static_cast<double>(within) / n};
}

// FNV-1a over the bits of every particle's position and velocity (in id order):
// two builds that give the same bits print the same value.
uint64_t state_fingerprint(const Simulation& sim) {
  uint64_t h = 14695981039346656037ull;
  auto add = [&](const void* data, size_t bytes) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t k = 0; k < bytes; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  for (size_t id = 0; id < sim.particle_count(); ++id) {
    const uint32_t i = sim.index_of_id(static_cast<uint32_t>(id));
    add(sim.positions()[i].data(), 3 * sizeof(float));
    add(sim.velocities()[i].data(), 3 * sizeof(float));
  }
  return h;
}

void bench(size_t count, double seconds, double warmup, double copy_bytes_per_s,
           const arfluid::cuda::sim::CudaOptions& options) {
  const arfluid::sim::SceneDesc scene = arfluid::sim::bench_scene(count);
  Simulation sim(scene, "bench scene", [options](const arfluid::sim::SolverSetup& setup) {
    return std::make_unique<arfluid::cuda::sim::CudaBackend>(setup, options);
  });
  const cudaStream_t stream = dynamic_cast<const arfluid::cuda::sim::CudaBackend&>(sim.backend()).stream();
  const int warm_steps = arfluid::sim::bench_warmup_steps(warmup, scene.rate);
  for (int k = 0; k < warm_steps; ++k) sim.step();
  const int substeps = sim.last_step().substeps;
  const PairCounts pairs = count_pairs(sim);
  std::printf("%10zu state after the warm-up (%d steps): FNV-1a of x, v 0x%016llx\n", sim.particle_count(), warm_steps,
              static_cast<unsigned long long>(state_fingerprint(sim)));
  const float dt = static_cast<float>(1.0 / scene.rate / substeps);
  auto& backend = const_cast<arfluid::cuda::sim::CudaBackend&>(dynamic_cast<const arfluid::cuda::sim::CudaBackend&>(sim.backend()));
  const arfluid::cuda::sim::CudaBackend::ListState lists_before = backend.list_state();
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
  const arfluid::cuda::sim::CudaBackend::ListState lists = backend.list_state();
  const int list_passes = 2 * sim.parameters().relaxation_passes;  // the pair passes but the one that makes the lists
  const size_t timed_substeps = 1 + static_cast<size_t>(per_batch) * substep_ms.size();
  const uint32_t stale = lists.grid_passes - lists_before.grid_passes;
  const double searched = stale ? static_cast<double>(lists.grid_particles - lists_before.grid_particles) /
                                      (static_cast<double>(stale) * static_cast<double>(sim.particle_count()))
                                : 0.0;
  std::printf("%10zu lists: margin %.3f h, drift at the end %.3f h; %u of %zu list-reading pair passes found them stale, "
              // The stretch of simulated time timed: after the warm-up, as far as the budget reaches.
              "where %.2f %% of the particles searched the grid; simulated t = %.2f-%.2f s\n",
              sim.particle_count(), lists.margin_over_h, lists.drift_over_h, stale,
              static_cast<size_t>(list_passes) * timed_substeps, 100.0 * searched, sim.time_s(),
              sim.time_s() + timed_substeps * dt);
  spent = 0;
  while (step_ms.size() < 5 || spent < 0.5 * budget_ms) {
    const double ms = event_ms(stream, [&] { sim.step(); });
    step_ms.push_back(ms);
    spent += ms;
  }
  // Where a substep's time goes: events between its launch groups, in the
  // order Simulation::substep enqueues them (viscosity + prediction, sort,
  // `relaxation_passes` × (densities, relaxation at its strength √κ_m Δt),
  // the last relaxation with the velocities + contacts), waited for once at
  // the end; medians over 50 substeps.
  const int passes = sim.parameters().relaxation_passes;
  const std::vector<float> kappa = arfluid::sim::relaxation_weights(passes);
  const int marks = 3 + 2 * passes;
  std::vector<cudaEvent_t> events(static_cast<size_t>(marks));
  for (cudaEvent_t& e : events) ARFLUID_CUDA_CHECK(cudaEventCreate(&e));
  std::vector<std::vector<double>> part_ms(static_cast<size_t>(marks - 1));
  for (int k = 0; k < 50; ++k) {
    int m = 0;
    auto mark = [&] { ARFLUID_CUDA_CHECK(cudaEventRecord(events[static_cast<size_t>(m++)], stream)); };
    mark();
    backend.predict(dt);
    mark();
    backend.sort_by_cell();
    mark();
    for (int pass = 0; pass < passes; ++pass) {
      backend.densities();
      mark();
      const float relaxation_dt = std::sqrt(kappa[static_cast<size_t>(pass)]) * dt;
      if (pass + 1 < passes) {
        backend.relaxation_displacements(relaxation_dt);
      } else {
        backend.relaxation_and_contacts(relaxation_dt, dt);
      }
      mark();
    }
    ARFLUID_CUDA_CHECK(cudaEventSynchronize(events.back()));
    for (int a = 0; a + 1 < marks; ++a) {
      float t = 0;
      ARFLUID_CUDA_CHECK(cudaEventElapsedTime(&t, events[static_cast<size_t>(a)], events[static_cast<size_t>(a) + 1]));
      part_ms[static_cast<size_t>(a)].push_back(t);
    }
  }
  for (cudaEvent_t& e : events) ARFLUID_CUDA_CHECK(cudaEventDestroy(e));
  std::printf("%10zu passes of one substep (ms, median of 50): viscosity+predict %.4f, sort %.4f", sim.particle_count(),
              median(part_ms[0]), median(part_ms[1]));
  for (int pass = 0; pass < passes; ++pass) {
    std::printf(", densities %.4f, %s %.4f", median(part_ms[static_cast<size_t>(2 + 2 * pass)]),
                pass + 1 < passes ? "relaxation" : "relaxation+velocities+contacts",
                median(part_ms[static_cast<size_t>(3 + 2 * pass)]));
  }
  std::printf("\n");
  const double ms = median(substep_ms);
  const int pair_passes = 1 + 2 * passes;  // viscosity, then densities and displacements per relaxation pass
  const double n = static_cast<double>(sim.particle_count());
  const double floor_ms = 1e3 * kFloorBytesPerParticle * n / copy_bytes_per_s;
  std::printf("%10zu %12.4f %12.1f %16.1f %10d %14.4f %15.1f %8zu %11.0f %9.1f %12.1f %12.1f %10.4f %8.2f\n",
              sim.particle_count(), ms, 1e3 / ms, 1e-6 * n / (ms * 1e-3), sim.last_step().substeps, median(step_ms),
              1e3 / median(step_ms), substep_ms.size(), pairs.candidates, pairs.within_h,
              1e-9 * pair_passes * pairs.candidates * n / (ms * 1e-3), 1e-9 * pair_passes * pairs.within_h * n / (ms * 1e-3),
              floor_ms, floor_ms / ms);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const arfluid::cuda::BenchArgs args = arfluid::cuda::bench_args_or_exit(
      argc, argv, "arfluid_cuda_sim_bench", "cuda sim", 3.0, {arfluid::sim::kBenchWarmup, arfluid::sim::kMaxBenchWarmup});
  const double seconds = args.seconds;
  const std::vector<size_t>& counts = args.counts;
  std::printf("bench cuda sim: substep = one grid sort + every pass; CUDA events on the backend's stream; medians\n");
  try {
    const double rate = copy_rate();
    std::printf("bench cuda sim: device-to-device copy %.2f TB/s (read + write, 1 GiB, median of 10); roofline = %.0f B a "
                "particle at that rate\n",
                1e-12 * rate, kFloorBytesPerParticle);
    std::printf("bench cuda sim: programmatic launches (cuda/launch.cuh) %s\n",
                arfluid::cuda::sim::programmatic_launch_available() ? "available" : "not available on this GPU or build");
    std::printf("%10s %12s %12s %16s %10s %14s %15s %8s %11s %9s %12s %12s %10s %8s\n", "particles", "ms/substep",
                "substeps/s", "M particle-sub/s", "sub/scene", "ms/scene-step", "scene steps/s", "batches", "cand/part",
                "nbr/part", "G cand/s", "G pairs/s", "floor ms", "floor/t");
    arfluid::cuda::sim::CudaOptions options;
    // ARFLUID_CUDA_LIST_MARGIN=M: the close lists' margin in h (CudaOptions::list_margin).
    if (const char* m = std::getenv("ARFLUID_CUDA_LIST_MARGIN")) {
      options.list_margin = static_cast<float>(std::atof(m));
      std::printf("bench cuda sim: list margin %.3f h\n", options.list_margin);
    }
    // ARFLUID_CUDA_CELLS=C: the grid's cells per h (CudaOptions::cells_per_h; 0, the default, by scene size).
    if (const char* cells = std::getenv("ARFLUID_CUDA_CELLS"); cells && std::atoi(cells) > 0) {
      options.cells_per_h = std::atoi(cells);
      std::printf("bench cuda sim: cells of h/%d\n", options.cells_per_h);
    }
    // ARFLUID_CUDA_X_SPLITS=S: cells split into S slabs along x (CudaOptions::x_splits).
    if (const char* x = std::getenv("ARFLUID_CUDA_X_SPLITS")) {
      options.x_splits = std::atoi(x);
      std::printf("bench cuda sim: cells split in %d along x\n", options.x_splits);
    }
    // ARFLUID_CUDA_PDL=0: the one-thread kernels launched the ordinary way (CudaOptions::programmatic_launch).
    if (const char* f = std::getenv("ARFLUID_CUDA_PDL"); f && std::string(f) == "0") {
      options.programmatic_launch = false;
      std::printf("bench cuda sim: no programmatic launches\n");
    }
    // ARFLUID_CUDA_FUSED_CONTACTS=0: the last relaxation and the contacts as two kernels (CudaOptions::fused_contacts).
    if (const char* f = std::getenv("ARFLUID_CUDA_FUSED_CONTACTS"); f && std::string(f) == "0") {
      options.fused_contacts = false;
      std::printf("bench cuda sim: the last relaxation and the contacts as two kernels\n");
    }
    for (size_t n : counts) bench(n, seconds, args.warmup, rate, options);
    // The same on a grid of cells of h (CudaOptions), with ARFLUID_CUDA_LAYOUTS=1.
    if (const char* all = std::getenv("ARFLUID_CUDA_LAYOUTS"); all && std::string(all) == "1") {
      for (int cells : {1, 2}) {
        std::printf("bench cuda sim: cells of h/%d at every count\n", cells);
        for (size_t n : counts) bench(n, seconds, args.warmup, rate, {cells});
      }
      for (float margin : {0.05f, 0.12f}) {
        std::printf("bench cuda sim: list margin %.2f h\n", margin);
        for (size_t n : counts) bench(n, seconds, args.warmup, rate, {0, margin});
      }
      const float margin = arfluid::cuda::sim::CudaOptions{}.list_margin;
      std::printf("bench cuda sim: the wide pair kernels at every count\n");
      for (size_t n : counts) bench(n, seconds, args.warmup, rate, {0, margin, 0});
      std::printf("bench cuda sim: the pair kernels without bounds at every count\n");
      for (size_t n : counts) bench(n, seconds, args.warmup, rate, {0, margin, std::numeric_limits<int>::max()});
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arfluid_cuda_sim_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
