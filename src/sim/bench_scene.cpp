// The solver throughput benchmark (see bench_scene.hpp).
#include "sim/bench_scene.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "runtime/machine.hpp"
#include "sim/simulation.hpp"

namespace arfluid::sim {

namespace {


double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

SceneDesc bench_scene(size_t particles) {
  const float s = 0.01f;
  // nx = nz = 2 ny and nx * ny * nz ≈ particles.
  const int ny = std::max(1, static_cast<int>(std::lround(std::cbrt(particles / 4.0))));
  const int nx = std::max(1, static_cast<int>(std::lround(std::sqrt(particles / static_cast<double>(ny)))));
  SceneDesc scene;
  scene.particle_spacing = s;
  scene.container = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(3.0f * nx * s, ny * s, 1.5f * nx * s)};
  scene.blocks = {{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(nx * s, ny * s, nx * s)}};
  return scene;
}

BenchResult bench_substeps(size_t particles, double seconds, const BackendFactory& backend, std::string* backend_line,
                           double warmup_s) {
  using clock = std::chrono::steady_clock;
  const SceneDesc scene = bench_scene(particles);
  Simulation sim(scene, "bench scene", backend);
  if (backend_line) *backend_line = sim.backend().describe();
  BenchResult r;
  r.particles = sim.particle_count();
  const int warm_steps = bench_warmup_steps(warmup_s, scene.rate);
  for (int k = 0; k < warm_steps; ++k) {
    sim.step();
    r.substeps_per_scene_step = sim.last_step().substeps;
  }
  const float dt = static_cast<float>(1.0 / scene.rate / r.substeps_per_scene_step);
  sim.wait();
  const auto probe_start = clock::now();
  sim.substep(dt);
  sim.wait();
  const double probe = std::chrono::duration<double>(clock::now() - probe_start).count();
  const int per_batch = std::max(1, static_cast<int>(0.05 / std::max(probe, 1e-7)));
  std::vector<double> batch_ms;
  const uint64_t builds_before = sim.list_builds();
  r.timed_from_s = sim.time_s() + dt;  // after the probe substep
  const auto start = clock::now();
  while (batch_ms.size() < 5 || std::chrono::duration<double>(clock::now() - start).count() < seconds) {
    const auto t0 = clock::now();
    for (int k = 0; k < per_batch; ++k) sim.substep(dt);
    sim.wait();
    batch_ms.push_back(std::chrono::duration<double, std::milli>(clock::now() - t0).count() / per_batch);
  }
  r.ms_per_substep = median(batch_ms);
  r.batches = static_cast<int>(batch_ms.size());
  r.list_builds_per_100 = 100.0 * static_cast<double>(sim.list_builds() - builds_before) / (static_cast<double>(r.batches) * per_batch);
  r.timed_to_s = r.timed_from_s + static_cast<double>(r.batches) * per_batch * dt;
  return r;
}

void print_bench_header(std::FILE* out) {
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  std::fprintf(out, "bench sim: machine: %u logical CPUs, %s; solver threads: %d\n", std::thread::hardware_concurrency(),
               cpu_model().c_str(), threads);
  std::fprintf(out, "bench sim: step = one solver substep; a scene step (1/rate s) = 'sub/scene' substeps (CFL); medians\n");
  std::fprintf(out, "%10s %12s %12s %18s %10s %15s %11s %13s\n", "particles", "ms/step", "steps/s", "ns/particle-step", "sub/scene",
               "scene steps/s", "builds/100", "sim t (s)");
}

void print_bench_row(std::FILE* out, const BenchResult& r) {
  std::fprintf(out, "%10zu %12.4f %12.1f %18.1f %10d %15.1f %11.1f %7.2f-%.2f\n", r.particles, r.ms_per_substep,
               1e3 / r.ms_per_substep, 1e6 * r.ms_per_substep / static_cast<double>(r.particles), r.substeps_per_scene_step,
               1e3 / (r.ms_per_substep * r.substeps_per_scene_step), r.list_builds_per_100, r.timed_from_s, r.timed_to_s);
  std::fflush(out);
}

}  // namespace arfluid::sim
