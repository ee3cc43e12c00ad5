// arfluid's entry point: parses the command line and dispatches to a subcommand.
//
// Exit codes: 0 success, 1 a runtime failure, 2 bad input (unknown command or
// option, a missing or malformed value, a bad file or device).
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "app/commands.hpp"
#include "app/version.hpp"
#include "runtime/errors.hpp"

namespace {

int usage_error(const std::string& what) {
  std::fprintf(stderr, "arfluid: %s\nRun 'arfluid --help' for usage.\n", what.c_str());
  return arfluid::kExitInputError;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace arfluid::app;
  CLI::App app{"arfluid: real-time augmented-reality fluid simulation", "arfluid"};
  app.set_version_flag("--version", arfluid::app::version_string());
  app.require_subcommand(0, 1);
  app.fallthrough(false);

  CommandFn run;
  register_track(app, run);
  register_calibrate(app, run);
  register_markers(app, run);
  register_sim(app, run);
  register_mesh(app, run);
  register_render(app, run);
  register_run(app, run);
  register_stress(app, run);
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks: arfluid bench <runtime|pipeline|sim|mesh|render|live|track> [options]");
  bench->require_subcommand(1);
  register_bench_runtime(*bench, run);
  register_bench_sim(*bench, run);
  register_bench_mesh(*bench, run);
  register_bench_render(*bench, run);
  register_bench_live(*bench, run);
  register_bench_track(*bench, run);
  register_bench_pipeline(*bench, run);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  } catch (const arfluid::InputError& e) {
    return usage_error(e.what());
  }

  try {
    if (!run) return run_default_demo();
    return run();
  } catch (const arfluid::InputError& e) {
    std::fprintf(stderr, "arfluid: %s\n", e.what());
    return arfluid::kExitInputError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arfluid: error: %s\n", e.what());
    return 1;
  }
}
