// The subcommands of `arfluid`, one file each.
//
// Each `register_*` adds its subcommand (options and all) to the parser and, in
// the subcommand's callback, stores in `run` what to execute once parsing has
// succeeded. `run` returns the process exit code. Bad input is reported by
// throwing arfluid::InputError (exit 2); main() prints it as one line.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace arfluid::app {

using CommandFn = std::function<int()>;

void register_track(CLI::App& app, CommandFn& run);      // cmd_track.cpp
void register_calibrate(CLI::App& app, CommandFn& run);  // cmd_calibrate.cpp
void register_markers(CLI::App& app, CommandFn& run);    // cmd_markers.cpp
void register_sim(CLI::App& app, CommandFn& run);        // cmd_sim.cpp
void register_mesh(CLI::App& app, CommandFn& run);       // cmd_mesh.cpp
void register_render(CLI::App& app, CommandFn& run);     // cmd_render.cpp
void register_stress(CLI::App& app, CommandFn& run);     // cmd_stress.cpp
void register_run(CLI::App& app, CommandFn& run);        // cmd_run.cpp: `run`, and `demo` (also the default: no subcommand)

// `arfluid bench <what>`: each adds a subcommand of `bench`.
void register_bench_runtime(CLI::App& bench, CommandFn& run);  // cmd_bench_runtime.cpp
void register_bench_sim(CLI::App& bench, CommandFn& run);      // cmd_bench_sim.cpp
void register_bench_mesh(CLI::App& bench, CommandFn& run);     // cmd_bench_mesh.cpp
void register_bench_stage(CLI::App& bench, CommandFn& run);    // cmd_bench_stage.cpp
void register_bench_render(CLI::App& bench, CommandFn& run);   // cmd_bench_render.cpp
void register_bench_live(CLI::App& bench, CommandFn& run);     // cmd_bench_live.cpp
void register_bench_track(CLI::App& bench, CommandFn& run);    // cmd_bench_track.cpp
void register_bench_pipeline(CLI::App& bench, CommandFn& run); // cmd_bench_pipeline.cpp

// The demo that `arfluid` runs with no subcommand: the live app on the synthetic camera.
int run_default_demo();  // cmd_run.cpp

}  // namespace arfluid::app
