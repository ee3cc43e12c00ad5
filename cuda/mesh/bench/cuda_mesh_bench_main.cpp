// `arfluid_cuda_mesh_bench [seconds] [count...]`: the GPU surface (colour
// field + marching cubes, cuda/mesh/) against the CPU one (src/mesh/) on the
// same particles, and the sim + mesh stage on the GPU in real time.
//
// Liquids: the dam break of `arfluid bench sim` (sim/bench_scene.hpp) of about
// `count` particles after 0.1 s on the CUDA backend (a moving, splashing
// surface), and lattice blocks of 100k and 1M particles. Per liquid: the GPU
// build from the particles on the device, timed with CUDA events on the
// mesher's stream (it waits four times for counts and once for the mesh, so
// this is its latency, mesh in the host's Mesh included) for about `seconds`,
// median, and its phases between those waits; then, from 30 more builds with
// CUDA events, the device time of the gather kernel, of pass 2 and of the
// mesh's download (with its bandwidth); the same with the upload from host
// memory; the CPU mesher (all OpenMP threads) on the same machine, median of
// its runs in `seconds`.
//
// Then the stage: 100 000 particles stepped at 120 scene steps a second (all
// CFL substeps of each) with a mesh every 4th step, both on the GPU, for 600
// steps; a step is on time when it (and its mesh) took at most 1/120 s. (The
// same with the mesh a step behind on a second thread: `arfluid bench stage
// --backend cuda`.)
// Defaults: 2 s, 100000 1000000.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <cuda_runtime_api.h>
#include <vector_functions.h>

#include "cuda/bench_args.hpp"
#include "cuda/cuda_check.hpp"
#include "cuda/device_info.hpp"
#include "cuda/mesh/surface_mesher.hpp"
#include "cuda/sim/cuda_backend.hpp"
#include "mesh/bench_scenes.hpp"
#include "mesh/lattice_shapes.hpp"
#include "mesh/surface_mesher.hpp"
#include "sim/bench_scene.hpp"
#include "sim/simulation.hpp"

namespace {

using arfluid::cuda::mesh::CudaSurfaceMesher;
using arfluid::mesh::Mesh;
using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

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

// Runs f until `seconds` have passed (at least 3 times), returns the median of what it returns.
template <class F>
double median_over(double seconds, F&& f) {
  std::vector<double> ms;
  const Clock::time_point t0 = Clock::now();
  while (ms.size() < 3 || ms_since(t0) < 1e3 * seconds) ms.push_back(f());
  return median(ms);
}

void bench_liquid(const std::string& name, const std::vector<Eigen::Vector3f>& particles, float spacing, double seconds) {
  arfluid::mesh::SurfaceParams p;
  p.particle_spacing = spacing;
  CudaSurfaceMesher gpu(p);
  arfluid::mesh::SurfaceMesher cpu(p);
  Mesh m;
  // The particles on the device, once; then builds from there.
  std::vector<float4> records;
  for (const Eigen::Vector3f& x : particles) records.push_back(make_float4(x.x(), x.y(), x.z(), 0.0f));
  float4* x = nullptr;
  ARFLUID_CUDA_CHECK(cudaMalloc(reinterpret_cast<void**>(&x), records.size() * sizeof(float4)));
  ARFLUID_CUDA_CHECK(cudaMemcpy(x, records.data(), records.size() * sizeof(float4), cudaMemcpyHostToDevice));
  const int n = static_cast<int>(particles.size());
  gpu.build_device(x, n, m);  // warm: buffers sized, kernels loaded
  std::vector<CudaSurfaceMesher::Phases> phases;
  const double device_ms = median_over(seconds, [&] {
    const double ms = event_ms(gpu.stream(), [&] { gpu.build_device(x, n, m); });
    phases.push_back(gpu.last_phases());
    return ms;
  });
  const size_t vertices = m.positions.size(), triangles = m.triangle_count();
  const int bricks = gpu.last_stats().field_bricks, surface = gpu.last_stats().surface_bricks;
  // Then a few builds with events around the gather, pass 2 and the download
  // (apart: the events' own cost stays out of the times above).
  std::vector<CudaSurfaceMesher::Phases> timed;
  gpu.time_kernels(true);
  for (int r = 0; r < 30; ++r) {
    gpu.build_device(x, n, m);
    timed.push_back(gpu.last_phases());
  }
  gpu.time_kernels(false);
  gpu.build(particles, m);
  const double upload_ms = median_over(seconds, [&] { return event_ms(gpu.stream(), [&] { gpu.build(particles, m); }); });
  ARFLUID_CUDA_CHECK(cudaFree(x));
  cpu.build(particles, m);
  const double cpu_ms = median_over(seconds, [&] {
    const Clock::time_point t0 = Clock::now();
    cpu.build(particles, m);
    return ms_since(t0);
  });
  std::printf("%-26s %9d %9d %8d %9zu %9zu %11.3f %11.3f %9.2f %8.1f\n", name.c_str(), n, bricks, surface, vertices,
              triangles, device_ms, upload_ms, cpu_ms, cpu_ms / device_ms);
  const auto phase = [&](double CudaSurfaceMesher::Phases::*field, const std::vector<CudaSurfaceMesher::Phases>& of) {
    std::vector<double> v;
    for (const CudaSurfaceMesher::Phases& q : of) v.push_back(q.*field);
    return median(v);
  };
  using P = CudaSurfaceMesher::Phases;
  std::printf("  gpu build's phases (host clock between its waits, medians, ms): box %.3f, grid + bricks %.3f, "
              "field + surface bricks %.3f, mesh size %.3f, mesh + copy %.3f, host %.3f\n",
              phase(&P::box, phases), phase(&P::bricks, phases), phase(&P::field, phases), phase(&P::size, phases),
              phase(&P::mesh, phases), phase(&P::host, phases));
  const double download_ms = phase(&P::download, timed);
  const double mesh_bytes = static_cast<double>(vertices) * 2 * sizeof(Eigen::Vector3f) + triangles * 3.0 * sizeof(uint32_t);
  std::printf("  of which on the device (CUDA events, %zu builds, medians, ms): gather %.3f, pass 2 %.3f, "
              "download %.3f (%.1f MB at %.1f GB/s)\n",
              timed.size(), phase(&P::gather, timed), phase(&P::pass2, timed), download_ms, mesh_bytes / 1e6,
              download_ms > 0 ? mesh_bytes / (download_ms * 1e6) : 0.0);
  std::fflush(stdout);
}

std::vector<Eigen::Vector3f> dam_break_after(size_t count, double seconds_simulated) {
  const arfluid::sim::SceneDesc scene = arfluid::sim::bench_scene(count);
  arfluid::sim::Simulation sim(scene, "bench scene", arfluid::cuda::sim::make_cuda_backend);
  const int steps = static_cast<int>(std::ceil(seconds_simulated * scene.rate));
  for (int k = 0; k < steps; ++k) {
    if (!sim.step()) throw std::runtime_error("the bench scene went non-finite");
  }
  return {sim.positions().begin(), sim.positions().end()};
}

// 120 scene steps a second of the 100k dam break, a mesh every 4th, on the GPU.
void bench_stage(size_t count, int steps, const arfluid::cuda::sim::CudaOptions& options = {}) {
  const arfluid::sim::SceneDesc scene = arfluid::sim::bench_scene(count);
  arfluid::sim::Simulation sim(scene, "bench scene", [options](const arfluid::sim::SolverSetup& setup) {
    return std::make_unique<arfluid::cuda::sim::CudaBackend>(setup, options);
  });
  const auto& backend = dynamic_cast<const arfluid::cuda::sim::CudaBackend&>(sim.backend());
  arfluid::mesh::SurfaceParams p;
  p.particle_spacing = scene.particle_spacing;
  CudaSurfaceMesher gpu(p);
  Mesh m;
  const double budget_ms = 1e3 / 120.0;
  std::vector<double> step_ms, sim_ms_of_late, mesh_ms;
  std::vector<int> substeps_of_late, substeps_of_all;
  int on_time = 0, late_meshed = 0;
  for (int k = 0; k < steps; ++k) {
    const Clock::time_point t0 = Clock::now();
    if (!sim.step()) throw std::runtime_error("the stage scene went non-finite");
    const double sim_ms = ms_since(t0);
    const bool meshed = k % 4 == 0;
    if (meshed) gpu.build_device(backend.device_positions(), static_cast<int>(sim.particle_count()), m);
    const double ms = ms_since(t0);
    if (meshed) mesh_ms.push_back(ms - sim_ms);
    step_ms.push_back(ms);
    on_time += ms <= budget_ms;
    substeps_of_all.push_back(sim.last_step().substeps);
    if (ms > budget_ms) {
      late_meshed += meshed;
      sim_ms_of_late.push_back(sim_ms);
      substeps_of_late.push_back(sim.last_step().substeps);
    }
  }
  // What the late steps were: meshed or not, their substeps and sim time.
  std::sort(substeps_of_all.begin(), substeps_of_all.end());
  std::sort(substeps_of_late.begin(), substeps_of_late.end());
  std::printf("stage: late steps %zu (%d with a mesh); their substeps %d-%d (all steps %d-%d), their sim median %.3f ms; "
              "mesh median %.3f ms, max %.3f ms\n",
              sim_ms_of_late.size(), late_meshed, substeps_of_late.empty() ? 0 : substeps_of_late.front(),
              substeps_of_late.empty() ? 0 : substeps_of_late.back(), substeps_of_all.front(), substeps_of_all.back(),
              sim_ms_of_late.empty() ? 0.0 : median(sim_ms_of_late), median(mesh_ms),
              *std::max_element(mesh_ms.begin(), mesh_ms.end()));
  std::sort(step_ms.begin(), step_ms.end());
  std::printf("stage: %zu particles, %d scene steps (%.1f substeps each), mesh every 4th: median %.3f ms, p99 %.3f ms, "
              "worst %.3f ms a step; %d of %d (%.2f %%) within 1/120 s; last mesh %zu triangles\n",
              sim.particle_count(), steps,
              static_cast<double>(std::accumulate(substeps_of_all.begin(), substeps_of_all.end(), 0)) / steps, median(step_ms),
              step_ms[static_cast<size_t>(0.99 * (steps - 1))], step_ms.back(), on_time, steps, 100.0 * on_time / steps,
              m.triangle_count());
}

}  // namespace

int main(int argc, char** argv) {
  const arfluid::cuda::BenchArgs args = arfluid::cuda::bench_args_or_exit(argc, argv, "arfluid_cuda_mesh_bench", "cuda mesh", 2.0);
  const double seconds = args.seconds;
  const std::vector<size_t>& counts = args.counts;
  std::printf("bench cuda mesh: colour field + marching cubes; GPU: CUDA events on the mesher's stream, medians; "
              "CPU: SurfaceMesher, wall clock, medians\n");
  std::printf("%-26s %9s %9s %8s %9s %9s %11s %11s %9s %8s\n", "liquid", "particles", "bricks", "surface", "vertices",
              "triangles", "gpu ms", "gpu+up ms", "cpu ms", "cpu/gpu");
  try {
    const float s = 0.01f;
    const auto all = [](const Eigen::Vector3f&) { return true; };
    for (size_t n : counts) bench_liquid("dam break " + std::to_string(n) + " at 0.1 s", dam_break_after(n, 0.1), s, seconds);
    const arfluid::mesh::BenchScene block = arfluid::mesh::make_bench_scene(arfluid::mesh::BenchSceneKind::block_100k);
    bench_liquid(block.name, block.positions, block.spacing, seconds);
    bench_liquid("block_1m", arfluid::mesh::lattice_fill(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(99 * s), s, all),
                 s, seconds);
    bench_stage(100000, 600);
    // The stage with thicker close-list margins (CudaOptions), with ARFLUID_CUDA_LAYOUTS=1.
    if (const char* all = std::getenv("ARFLUID_CUDA_LAYOUTS"); all && std::string(all) == "1") {
      for (float factor : {4.0f, 6.0f}) {
        std::printf("stage with the list margin at %.1f times the last substep's motion:\n", factor);
        bench_stage(100000, 600, {2, factor});
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arfluid_cuda_mesh_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
