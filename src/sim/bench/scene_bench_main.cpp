// `arfluid_scene_bench SCENE SECONDS [--spacing S]`: wall time per simulated
// second of a scene file, and how compressed the liquid was (issue 18).
//
// Runs the scene for SECONDS of simulated time in whole scene steps (the
// substeps each step's own rule chooses), timing only `Simulation::step()`.
// After every step (untimed) it reads the densities the step's last relaxation
// measured — at the predicted positions, before that relaxation's correction,
// walls included — and takes the step's density error as the mean over
// particles of the compression max(0, ρ_i/ρ0 − 1). The table gives the mean and
// the maximum of that per-step error over the run, the largest single
// particle's compression, wall s per simulated s, ns per particle-substep and
// neighbour-list builds per 100 substeps.
// `--spacing` replaces the file's particle_spacing (the same scene finer).
// Uses only Simulation's public interface, so the same file measures an older
// solver built from an earlier commit.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "runtime/errors.hpp"
#include "sim/scene_file.hpp"
#include "sim/simulation.hpp"

namespace {

int usage() {
  std::fprintf(stderr, "usage: arfluid_scene_bench SCENE SECONDS [--spacing S]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace arfluid::sim;
  using clock = std::chrono::steady_clock;
  if (argc != 3 && argc != 5) return usage();
  const double seconds = std::atof(argv[2]);
  if (!(seconds > 0) || seconds > 3600) {
    std::fprintf(stderr, "arfluid_scene_bench: SECONDS: expected a number in (0, 3600], got '%s'\n", argv[2]);
    return 2;
  }
  try {
    SceneDesc scene = load_scene(argv[1]);
    if (argc == 5) {
      if (std::string(argv[3]) != "--spacing") return usage();
      const double s = std::atof(argv[4]);
      if (!(s > 0) || s > 1) {
        std::fprintf(stderr, "arfluid_scene_bench: --spacing: expected a length in (0, 1] m, got '%s'\n", argv[4]);
        return 2;
      }
      scene.particle_spacing = static_cast<float>(s);
    }
    Simulation sim(scene, argv[1]);
    const float rho0 = sim.parameters().rest_density;
    const int steps = static_cast<int>(std::lround(seconds * scene.rate));
    double wall_s = 0, err_sum = 0, err_max = 0, particle_max = 0;
    uint64_t substeps = 0, penetrations = 0, overflow = 0;
    int max_sub = 0, done = 0;
    for (; done < steps; ++done) {
      const auto t0 = clock::now();
      const bool ok = sim.step();
      sim.wait();
      wall_s += std::chrono::duration<double>(clock::now() - t0).count();
      if (!ok) break;
      substeps += static_cast<uint64_t>(sim.last_step().substeps);
      max_sub = std::max(max_sub, sim.last_step().substeps);
      penetrations += sim.last_step().penetrations;
      overflow += sim.last_step().neighbour_overflow;
      double sum = 0, worst = 0;
      for (float rho : sim.densities()) {
        const double e = std::max(0.0, static_cast<double>(rho) / rho0 - 1.0);
        sum += e;
        worst = std::max(worst, e);
      }
      const double err = sum / static_cast<double>(sim.particle_count());
      err_sum += err;
      err_max = std::max(err_max, err);
      particle_max = std::max(particle_max, worst);
    }
#ifdef _OPENMP
    const int threads = omp_get_max_threads();
#else
    const int threads = 1;
#endif
    const double sim_s = done / scene.rate;
    std::printf("scene bench: %s, spacing %.6g m, %d solver threads\n", argv[1], scene.particle_spacing, threads);
    std::printf("%10s %8s %9s %12s %9s %9s %10s %10s %10s %12s %6s %11s\n", "particles", "sim s", "wall s", "wall/sim s",
                "substeps", "sub/step", "ns/p-sub", "err mean%", "err max%", "particle max%", "pen", "builds/100");
    std::printf("%10zu %8.3f %9.2f %12.2f %9llu %9.2f %10.1f %10.3f %10.3f %12.2f %6llu %11.1f\n", sim.particle_count(), sim_s,
                wall_s, wall_s / sim_s, static_cast<unsigned long long>(substeps),
                static_cast<double>(substeps) / std::max(done, 1), 1e9 * wall_s / (static_cast<double>(substeps) * sim.particle_count()),
                100.0 * err_sum / std::max(done, 1), 100.0 * err_max, 100.0 * particle_max,
                static_cast<unsigned long long>(penetrations), 100.0 * static_cast<double>(sim.list_builds()) / std::max<uint64_t>(substeps, 1));
    if (overflow) std::printf("scene bench: %llu neighbours dropped (list overflow)\n", static_cast<unsigned long long>(overflow));
    if (sim.nan()) {
      std::printf("scene bench: NaN at step %llu, particle %u\n", static_cast<unsigned long long>(sim.nan()->step),
                  sim.nan()->particle_id);
      return 1;
    }
    std::printf("scene bench: max substeps in a step %d\n", max_sub);
    return 0;
  } catch (const arfluid::InputError& e) {
    std::fprintf(stderr, "arfluid_scene_bench: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arfluid_scene_bench: %s\n", e.what());
    return 1;
  }
}
