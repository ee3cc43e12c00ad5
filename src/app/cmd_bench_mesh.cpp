// `arfluid bench mesh`: milliseconds per surface mesh (the CPU SurfaceMesher, or the GPU one with --backend cuda;
// default resolution) for the benchmark liquids of mesh/bench_scenes.hpp —
// 10k and 100k particles, and a thin sheet against a full block to show the
// cost follows the surface and the particles, not the bounding box.
// Prints the machine, then one row per liquid with the median and the spread.
// SIGINT/SIGTERM stop it after the build in hand: the liquid in hand gets a
// row of the builds timed so far, the exit is 128 + the signal.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/stop_signal.hpp"
#include "mesh/bench_scenes.hpp"
#include "mesh/surface_backend.hpp"
#include "runtime/machine.hpp"

namespace arfluid::app {

namespace {

struct BenchMeshOptions {
  int repeats = 30;
  int threads = 0;
  std::string backend = "cpu";
};

int run_bench_mesh(const BenchMeshOptions& o) {
#ifdef _OPENMP
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  const mesh::SurfaceBackendPick backend = mesh::pick_surface_backend(o.backend);
  if (!backend.note.empty()) std::fprintf(stderr, "arfluid: bench mesh: %s\n", backend.note.c_str());
  if (backend.name != "cpu") {
    mesh::SurfaceParams probe;
    probe.particle_spacing = 0.01f;
    std::printf("arfluid bench mesh: backend %s\n", backend.factory(probe)->describe().c_str());
  }
  std::printf("arfluid bench mesh: %s, nproc %u, load average %.2f, %d mesher thread%s, %d timed builds per liquid "
              "after 3 warm-ups\n",
              cpu_model().c_str(), std::thread::hardware_concurrency(), load_average(), threads, threads == 1 ? "" : "s",
              o.repeats);
  std::printf("%-11s %9s %10s %11s %13s %9s %11s %9s %9s %11s\n", "liquid", "particles", "box nodes", "field nodes",
              "surface nodes", "triangles", "wall median", "min", "max", "cpu median");
  std::fflush(stdout);
  const StopPolling polling;
  for (int k = 0; k < mesh::kBenchSceneCount; ++k) {
    const mesh::BenchScene scene = mesh::make_bench_scene(static_cast<mesh::BenchSceneKind>(k));
    mesh::SurfaceParams params;
    params.particle_spacing = scene.spacing;
    const std::unique_ptr<mesh::SurfaceBackend> mesher = backend.factory(params);
    mesh::Mesh m;
    std::vector<double> ms, cpu;
    for (int r = 0; r < o.repeats + 3 && !stop_requested(); ++r) {
      const double c0 = process_cpu_ns() * 1e-6;
      const auto t0 = std::chrono::steady_clock::now();
      mesher->build(scene.positions, m);
      const auto t1 = std::chrono::steady_clock::now();
      const double c1 = process_cpu_ns() * 1e-6;
      if (r < 3) continue;
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      cpu.push_back(c1 - c0);
    }
    if (ms.empty()) {  // stopped during the warm-ups
      return report_stopped("bench mesh", std::to_string(k) + " of " + std::to_string(mesh::kBenchSceneCount) +
                                              " liquids; the rows above are complete");
    }
    std::sort(ms.begin(), ms.end());
    std::sort(cpu.begin(), cpu.end());
    const auto& st = mesher->last_stats();
    constexpr int64_t kNodes = mesh::BrickField::kBrickNodes;
    std::printf("%-11s %9zu %10lld %11lld %13lld %9zu %8.2f ms %6.2f ms %6.2f ms %8.2f ms%s\n", scene.name.c_str(),
                scene.positions.size(), static_cast<long long>(st.box_nodes),
                static_cast<long long>(st.field_bricks * kNodes), static_cast<long long>(st.surface_bricks * kNodes),
                m.triangle_count(), ms[ms.size() / 2], ms.front(), ms.back(), cpu[cpu.size() / 2],
                static_cast<int>(ms.size()) < o.repeats ? (" (" + std::to_string(ms.size()) + " builds)").c_str() : "");
    std::fflush(stdout);
    if (stop_requested()) {
      return report_stopped("bench mesh", std::to_string(k + 1) + " of " + std::to_string(mesh::kBenchSceneCount) +
                                              " liquids (" + std::to_string(ms.size()) + " timed builds of the last)");
    }
  }
  std::printf("target: 10k particles under 8 ms per mesh (wall) on 2 cores (block_10k, ball_10k); cpu = all threads' "
              "CPU time, which a loaded machine inflates less than wall time\n");
  return 0;
}

}  // namespace

void register_bench_mesh(CLI::App& bench, CommandFn& run) {
  auto o = std::make_shared<BenchMeshOptions>();
  CLI::App* cmd = bench.add_subcommand("mesh", "ms per surface mesh for 10k and 100k particles, thin sheet vs full block");
  cmd->add_option("--repeats", o->repeats, "Timed builds per liquid")->capture_default_str()->check(integer_in(1, 100000));
  cmd->add_option("--threads", o->threads, "Mesher threads (0: all cores)")->capture_default_str()->check(integer_in(0, 1024));
  cmd->add_option("--backend", o->backend,
                  "cpu, cuda or auto; on cuda the time includes the upload of the particles and the mesh's copy back")
      ->capture_default_str();
  cmd->callback([o, &run] { run = [o] { return run_bench_mesh(*o); }; });
}

}  // namespace arfluid::app
