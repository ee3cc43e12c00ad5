// `arfluid sim`: headless simulation of a scene file, dumping particles.
//
//   arfluid sim --scene F --steps N --dump-every K --out DIR [--backend cpu|cuda|auto]
//
// Writes DIR/particles_NNNNNN.csv for step 0, every K-th step and the last one
// (N = step; step n is at t = n / rate; substeps stay internal). Solids follow
// their `path` keyframes; tool-attached solids without a path hold their
// `position`/`rotation`, read as world coordinates. Dumps are written atomically,
// so a crash or a NaN (reported with its step and particle, exit 1) keeps every
// dump already written intact. A non-empty DIR is refused unless --overwrite
// (app/out_dir.hpp). SIGINT/SIGTERM stop it after the step in hand, saying how
// far it got (exit 128 + the signal). A progress line goes to a terminal's
// stderr on long runs (app/progress.hpp), a summary to stdout at the end. With --mesh, each dump also gets the liquid's
// surface beside it, DIR/mesh_NNNNNN.ply (mesh stage defaults at the scene's
// particle spacing; binary PLY, written atomically).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/out_dir.hpp"
#include "app/progress.hpp"
#include "app/stop_signal.hpp"
#include "mesh/ply.hpp"
#include "mesh/surface_backend.hpp"
#include "runtime/errors.hpp"
#include "sim/backend_choice.hpp"
#include "sim/particles_csv.hpp"
#include "sim/scene_file.hpp"
#include "sim/simulation.hpp"

namespace arfluid::app {

namespace {

struct SimOptions {
  std::string scene;
  long long steps = 0;
  long long dump_every = 1;
  std::string out;
  std::string backend = "auto";
  bool mesh = false;
  bool overwrite = false;
};

bool sim_owns(const std::string& name) {
  return numbered_name(name, "particles_", ".csv") || numbered_name(name, "mesh_", ".ply");
}

int run_sim(const SimOptions& o) {
  const sim::SceneDesc scene = sim::load_scene(o.scene);
  const sim::BackendPick backend = sim::pick_backend(o.backend, scene);
  if (!backend.note.empty()) std::fprintf(stderr, "arfluid: sim: %s\n", backend.note.c_str());
  sim::Simulation simulation(scene, o.scene, backend.factory);
  const int removed = prepare_out_dir(o.out, o.overwrite, sim_owns);
  if (removed > 0) std::printf("sim: --overwrite: removed %d files of an earlier run from %s\n", removed, o.out.c_str());

  const std::filesystem::path out(o.out);
  long long dumps = 0;
  // The surface on the simulation's own hardware: a CUDA simulation is meshed on the device.
  std::unique_ptr<mesh::SurfaceBackend> mesher;
  mesh::Mesh surface;
  if (o.mesh) {
    mesh::SurfaceParams surface_params;
    surface_params.particle_spacing = scene.particle_spacing;
    mesher = mesh::pick_surface_backend(backend.name).factory(surface_params);
  }
  auto dump = [&](uint64_t step) {
    sim::write_particles_csv((out / sim::dump_name(step)).string(), simulation);
    if (mesher) {
      mesher->build(simulation, surface);
      surface.frame_id = static_cast<FrameId>(step);
      surface.t_ns = s_to_ns(static_cast<double>(step) / scene.rate);
      char name[32];
      std::snprintf(name, sizeof name, "mesh_%06llu.ply", static_cast<unsigned long long>(step));
      mesh::write_ply((out / name).string(), surface);
    }
    ++dumps;
  };

  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const StopPolling polling;
  Progress progress("sim", "step", o.steps);
  long long substeps = 0;
  uint64_t penetrations = 0, contacts = 0, overflow = 0, cfl_limited = 0;
  float max_speed = 0;

  dump(0);
  for (long long step = 1; step <= o.steps; ++step) {
    if (stop_requested()) {
      progress.finish();
      std::fprintf(stderr, "arfluid: sim: stopped by %s after step %lld of %lld; the %lld dumps in %s are complete\n",
                   stop_signal_name(), step - 1, o.steps, dumps, o.out.c_str());
      return stopped_exit_code();
    }
    simulation.drive_solids_by_path();
    if (!simulation.step()) {
      const sim::NanReport& nan = *simulation.nan();
      progress.finish();
      std::fprintf(stderr,
                   "arfluid: sim: non-finite position or velocity at step %llu (t = %.6f s), particle id %u; "
                   "stopped, the %lld dumps in %s are intact\n",
                   static_cast<unsigned long long>(nan.step), static_cast<double>(nan.step) / scene.rate, nan.particle_id,
                   dumps, o.out.c_str());
      return 1;
    }
    const sim::StepStats& st = simulation.last_step();
    substeps += st.substeps;
    penetrations += st.penetrations;
    contacts += st.contacts;
    overflow += st.neighbour_overflow;
    cfl_limited += st.cfl_limited;
    max_speed = std::max(max_speed, st.max_speed);
    if (step % o.dump_every == 0 || step == o.steps) dump(static_cast<uint64_t>(step));
    progress.update(step);
  }
  progress.finish();

  const double elapsed = std::chrono::duration<double>(clock::now() - start).count();
  std::printf(
      "sim: %lld steps (%lld substeps) of %zu particles on the %s backend, %.3f s simulated in %.2f s: %.1f steps/s (%.1f substeps/s)\n"
      "sim: max speed %.3f m/s; penetrations found %llu (contacts resolved %llu); %lld dumps in %s\n",
      o.steps, substeps, simulation.particle_count(), simulation.backend().name(), simulation.time_s(), elapsed, o.steps / std::max(elapsed, 1e-9),
      substeps / std::max(elapsed, 1e-9), max_speed, static_cast<unsigned long long>(penetrations),
      static_cast<unsigned long long>(contacts), dumps, o.out.c_str());
  if (overflow > 0) std::printf("sim: warning: %llu neighbour pairs beyond the list capacity were dropped\n", static_cast<unsigned long long>(overflow));
  if (cfl_limited > 0) {
    std::printf("sim: warning: %llu steps needed more than fluid.max_substeps = %d substeps for the CFL limit\n",
                static_cast<unsigned long long>(cfl_limited), simulation.parameters().max_substeps);
  }
  return 0;
}

}  // namespace

void register_sim(CLI::App& app, CommandFn& run) {
  auto opts = std::make_shared<SimOptions>();
  CLI::App* cmd = app.add_subcommand("sim", "Headless simulation: particles_NNNNNN.csv dumps of a scene");
  cmd->add_option("--scene", opts->scene, "Scene file (OpenCV FileStorage YAML)")->required()->check(non_empty_path());
  cmd->add_option("--steps", opts->steps, "Scene steps to simulate (step n is at t = n / rate)")
      ->required()
      ->check(integer_in(0, 1'000'000'000));
  cmd->add_option("--dump-every", opts->dump_every, "Dump every K-th step (step 0 and the last are always dumped)")
      ->capture_default_str()
      ->check(integer_in(1, 1'000'000'000));
  cmd->add_option("--out", opts->out, "Output directory (created if missing; refused when not empty, unless --overwrite)")
      ->required()
      ->check(non_empty_path());
  cmd->add_flag("--overwrite", opts->overwrite,
                "Use a non-empty --out: first remove the particles_*.csv and mesh_*.ply an earlier run left there");
  cmd->add_option("--backend", opts->backend, "cpu, cuda or auto (auto: cuda when built, a device is present and the scene runs on it)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cpu", "cuda", "auto"}));
  cmd->add_flag("--mesh", opts->mesh, "Also write DIR/mesh_NNNNNN.ply, the liquid surface, beside every particle dump");
  cmd->callback([opts, &run] { run = [opts] { return run_sim(*opts); }; });
}

}  // namespace arfluid::app
