// Throughput benchmark of the CPU solver, shared by `arfluid bench sim` and the
// core-only `arfluid_sim_bench` executable, so both print the same table.
//
// The scene is a dam break of about `particles` particles (spacing 1 cm, a
// column 2:1:2 against the back wall of a tank three times as long): the timings
// include a moving free surface, splashes and wall contacts, not a liquid at
// rest. After 0.1 s of simulated time, solver substeps are timed in batches of
// ~50 ms for about `seconds`; the median batch gives ms per substep.
// A "step" in the table is ONE SOLVER SUBSTEP (neighbour grid and lists,
// viscosity, prediction, relaxation, contacts); a scene step of 1/rate s takes
// `sub/scene` of them (CFL), and scene steps/s is printed too. The neighbour
// lists are rebuilt only every few substeps; `builds/100` says how often.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>

#include "sim/scene.hpp"
#include "sim/solver_backend.hpp"

namespace arfluid::sim {

SceneDesc bench_scene(size_t particles);

// The simulated time run before the timing starts (s), by default, and at most.
inline constexpr double kBenchWarmup = 0.1, kMaxBenchWarmup = 60;

// Scene steps of the warm-up: warmup_s of simulated time, at least one step.
inline int bench_warmup_steps(double warmup_s, double rate) {
  return std::max(1, static_cast<int>(std::ceil(warmup_s * rate)));
}

struct BenchResult {
  size_t particles = 0;
  double ms_per_substep = 0;  // median over batches
  int substeps_per_scene_step = 0;
  int batches = 0;
  double list_builds_per_100 = 0;  // neighbour-list rebuilds per 100 timed substeps (Verlet lists)
  // The stretch of the scene's simulated time the timed substeps covered (s):
  // it starts after the warm-up (0.1 s unless asked) and runs as far as the time budget
  // allows, so a faster count times a later, more violent stretch of the dam
  // break (the column's collapse, then the wave on the far wall).
  double timed_from_s = 0, timed_to_s = 0;
};

// On the backend `backend` makes (the CPU's when empty); each batch ends by
// waiting for the backend, so a GPU's batches are timed to their completion.
// `backend_line`, when given, receives the backend's describe().
BenchResult bench_substeps(size_t particles, double seconds, const BackendFactory& backend = {},
                           std::string* backend_line = nullptr, double warmup_s = kBenchWarmup);

// Machine line: logical CPUs, CPU model, solver threads.
void print_bench_header(std::FILE* out);
void print_bench_row(std::FILE* out, const BenchResult& r);

}  // namespace arfluid::sim
