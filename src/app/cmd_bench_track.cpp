// `arfluid bench track`: the tracking stage on the synthetic camera's hard
// sequences (motion blur, noise, light, the hand, fast stirring), scored
// against the truth beside plain OpenCV aruco on the same frames
// (src/tracking/bench/sequence_bench.hpp).
//
//   arfluid bench track [--input synthetic:PRESET]... [--frames N] [--noise G]
//                       [--exposure S] [--seed N] [--calib F] [--save-frames DIR]
//
// SIGINT/SIGTERM stop it after the sequence in hand (its frames saved whole):
// the reports measured are printed, the exit is 128 + the signal.
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/out_dir.hpp"
#include "app/stop_signal.hpp"
#include "capture/calibration.hpp"
#include "capture/synthetic_script.hpp"
#include "runtime/errors.hpp"
#include "runtime/machine.hpp"
#include "tracking/bench/sequence_bench.hpp"

namespace arfluid::app {

namespace {

struct BenchTrackOptions {
  std::vector<std::string> inputs;
  tracking::SequenceOptions sequence;
  bool overwrite = false;
};

// --save-frames writes PRESET_NNNNNN.png.
bool saved_frame(const std::string& name) {
  for (const char* preset : {"default_", "still_", "fast_", "hidden_", "stir_", "far_"})
    if (numbered_name(name, preset, ".png")) return true;
  return false;
}

int run_bench_track(const BenchTrackOptions& o) {
  cv::setNumThreads(1);
  // Every input checked before any work: the scripts, the lens, the frames' folder.
  std::vector<std::string> inputs = o.inputs;
  if (inputs.empty()) inputs = {"synthetic:stir", "synthetic:still", "synthetic:far"};
  for (const std::string& input : inputs) {
    if (input.rfind("synthetic", 0) != 0 || input == "synthetic:charuco")
      throw InputError(input, "bench track needs a synthetic script with truth: synthetic[:default|still|fast|hidden|stir|far]");
    capture::SyntheticScript::preset(input.size() > 10 ? input.substr(10) : "default", input);
  }
  if (!o.sequence.calib.empty()) capture::load_calibration(o.sequence.calib);
  if (!o.sequence.save_frames.empty()) {
    const int removed = prepare_out_dir(o.sequence.save_frames, o.overwrite, saved_frame, "--save-frames");
    if (removed > 0)
      std::printf("bench track: --overwrite: removed %d frames of an earlier run from %s\n", removed,
                  o.sequence.save_frames.c_str());
  }
  std::printf("arfluid bench track on %u cores, %s, load %.2f; tracking on one core (cv::setNumThreads(1))\n",
              std::thread::hardware_concurrency(), cpu_model().c_str(), load_average());
  std::fflush(stdout);
  const StopPolling polling("arfluid: bench track: stopping after the sequence in hand (Ctrl-C again ends at once)\n");
  size_t done = 0;
  for (const std::string& input : inputs) {
    if (stop_requested()) break;
    tracking::SequenceOptions so = o.sequence;
    so.input = input;
    tracking::print_sequence_report(so, tracking::run_sequence(so));
    std::fflush(stdout);
    ++done;
  }
  if (stop_requested())
    return report_stopped("bench track", std::to_string(done) + " of " + std::to_string(inputs.size()) + " sequences");
  return 0;
}

}  // namespace

void register_bench_track(CLI::App& bench, CommandFn& run) {
  auto o = std::make_shared<BenchTrackOptions>();
  CLI::App* cmd = bench.add_subcommand("track", "Tracking on hard synthetic sequences against truth, beside plain OpenCV aruco");
  cmd->add_option("--input", o->inputs, "synthetic:PRESET, repeatable (default: stir, still and far)");
  cmd->add_option("--frames", o->sequence.frames, "frames per sequence (default: the whole script: stir 6.5 s, still 3 s, others 5 s)")
      ->check(integer_in(1, 100000));
  cmd->add_option("--noise", o->sequence.noise, "sensor noise, grey levels")->capture_default_str()->check(real_in(0, 100));
  cmd->add_option("--exposure", o->sequence.exposure_s, "exposure time, s (0: no motion blur)")->capture_default_str()->check(real_in(0, 1));
  cmd->add_option("--seed", o->sequence.seed, "the sensor noise's seed (another noise realisation of the same script)")
      ->capture_default_str()
      ->check(CLI::Range(1ULL, 1ULL << 62));
  cmd->add_option("--calib", o->sequence.calib, "calibration the synthetic camera films through (its distortion too); default its exact one");
  cmd->add_option("--save-frames", o->sequence.save_frames,
                  "write every frame as PRESET_NNNNNN.png into this folder (refused when not empty, unless --overwrite)")
      ->check(non_empty_path());
  cmd->add_flag("--overwrite", o->overwrite,
                "Use a non-empty --save-frames folder: first remove the PRESET_NNNNNN.png an earlier run left there");
  cmd->callback([o, &run] { run = [o] { return run_bench_track(*o); }; });
}

}  // namespace arfluid::app
