// arfluid's entry point: parses the command line and dispatches to a subcommand.
//
// Exit codes: 0 success, 1 a runtime failure, 2 bad input (unknown command or
// option, a missing or malformed value, a bad file or device).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/stop_signal.hpp"
#include "app/version.hpp"
#include "runtime/errors.hpp"

namespace {

int usage_error(const std::string& what) {
  std::fprintf(stderr, "arfluid: %s\nRun 'arfluid --help' for usage.\n", what.c_str());
  return arfluid::kExitInputError;
}

// The first word that should name a command (or a bench) and does not, with
// the words before it: "bench frob". None of our commands takes a positional
// argument, so a word right after the program or a command is always one.
std::string unknown_command(CLI::App& app, int argc, char** argv) {
  CLI::App* at = &app;
  std::string words;
  for (int i = 1; i < argc && at != nullptr; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-' || at->get_subcommands({}).empty()) return {};
    CLI::App* next = nullptr;
    for (CLI::App* sub : at->get_subcommands({})) {
      if (sub->check_name(word)) next = sub;
    }
    words += (words.empty() ? "" : " ") + word;
    if (next == nullptr) return words;
    at = next;
  }
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  // Library chatter stays off stderr (one line per fault, ours): FFmpeg's
  // "moov atom not found" and OpenCV's own warnings, unless the user asks for them.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET
  setenv("OPENCV_LOG_LEVEL", "ERROR", 0);
  using namespace arfluid::app;
  CLI::App app{"arfluid: real-time augmented-reality fluid simulation", "arfluid"};
  app.set_version_flag("--version", arfluid::app::version_string());
  app.require_subcommand(0, 1);
  app.fallthrough(false);

  CommandFn run;
#if !ARFLUID_CORE_APP
  register_track(app, run);
  register_calibrate(app, run);
  register_markers(app, run);
#endif
  register_sim(app, run);
  register_mesh(app, run);
#if !ARFLUID_CORE_APP
  register_render(app, run);
  register_run(app, run);
  register_stress(app, run);
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks: arfluid bench <runtime|pipeline|sim|mesh|render|live|track> [options]");
#else
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks: arfluid bench <runtime|pipeline|sim|mesh> [options] (core-only build)");
#endif
  bench->require_subcommand(1);
  register_bench_runtime(*bench, run);
  register_bench_sim(*bench, run);
  register_bench_mesh(*bench, run);
  register_bench_stage(*bench, run);
#if !ARFLUID_CORE_APP
  register_bench_render(*bench, run);
  register_bench_live(*bench, run);
  register_bench_track(*bench, run);
#endif
  register_bench_pipeline(*bench, run);

  arfluid::app::install_stop_handlers();
  if (const std::string unknown = unknown_command(app, argc, argv); !unknown.empty())
    return usage_error("unknown command " + arfluid::app::as_typed(unknown));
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
#if ARFLUID_CORE_APP
    // No live app without OpenCV and Vulkan: say what this build has.
    if (!run) return usage_error("this core-only build has no live app; its commands: sim, mesh, bench runtime|pipeline|sim|mesh");
#else
    if (!run) return run_default_demo();
#endif
    return run();
  } catch (const arfluid::InputError& e) {
    std::fprintf(stderr, "arfluid: %s\n", e.what());
    return arfluid::kExitInputError;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "arfluid: out of memory: the input asks for more memory than this machine has\n");
    return arfluid::kExitInputError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arfluid: error: %s\n", e.what());
    return 1;
  }
}
