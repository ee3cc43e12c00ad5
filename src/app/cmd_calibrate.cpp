// `arfluid calibrate`: camera calibration from ChArUco board views — a folder
// of images, an image pattern, a video, a live camera (a view is taken every
// half second while the board is seen, until --views are collected), or
// `synthetic:charuco`, the synthetic camera filming the board the options
// describe (its true calibration is calib/synthetic_1280x720.yaml). A
// terminal shows the frames and views so far, then the solve (app/progress.hpp).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/progress.hpp"
#include "app/stop_signal.hpp"
#include "capture/calibration.hpp"
#include "capture/charuco_calibration.hpp"
#include "capture/frame_source.hpp"
#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"

namespace arfluid::app {

namespace {

struct CalibrateOptions {
  std::string input, out;
  capture::CharucoBoardSpec board;
  int views = 30, min_corners = 8;
  bool views_given = false;  // --views on the command line
};

int run_calibrate(const CalibrateOptions& o) {
  check_output_path(o.out, "the calibration file");
  const std::string ext = std::filesystem::path(o.out).extension().string();
  if (ext != ".yaml" && ext != ".yml" && ext != ".json")
    throw InputError(o.out, "--out must end in .yaml, .yml or .json");
  capture::CharucoCalibrator calibrator(o.board, o.min_corners);
  if (o.input.rfind("synthetic", 0) == 0 && o.input != "synthetic:charuco")
    throw InputError("--input " + o.input,
                     "this synthetic script shows no ChArUco board; use synthetic:charuco, a camera, video or images");
  capture::SourceOptions so;
  so.spec = o.input;
  so.charuco = o.board;
  auto source = capture::open_source(so);
  if (o.views_given && !source->live())
    throw InputError("--views", "applies only to a camera; " + o.input +
                                    " is calibrated from every frame it holds");
  std::int64_t last_view_ns = 0;
  int seen = 0;
  const StopPolling polling;
  // A camera is counted in views (it runs until --views are taken), anything else in frames.
  Progress progress("calibrate", source->live() ? "view" : "frame", source->live() ? o.views : 0);
  while (calibrator.views() < o.views || !source->live()) {
    if (stop_requested()) {
      progress.finish();
      std::fprintf(stderr, "arfluid: calibrate: stopped by %s after %d frames (%d views); nothing written\n",
                   stop_signal_name(), seen, calibrator.views());
      return stopped_exit_code();
    }
    auto f = source->grab();
    if (!f) break;
    ++seen;
    if (source->live() && f->t_ns - last_view_ns < 500'000'000) continue;
    const int before = calibrator.views();
    const int corners = calibrator.add_view(f->value.bgr, source->name() + " frame " + std::to_string(f->frame_id));
    if (calibrator.views() > before) last_view_ns = f->t_ns;
    progress.finish();  // the line below, then the progress line again
    std::printf("view %lld: %d corners%s\n", static_cast<long long>(f->frame_id), corners,
                calibrator.views() > before ? "" : " (skipped)");
    std::fflush(stdout);
    if (source->live()) progress.update(calibrator.views(), std::to_string(seen) + " frames");
    else progress.update(seen, std::to_string(calibrator.views()) + " views");
  }
  progress.finish();
  Activity solve("calibrate", 1);
  solve.step("solving for the camera from " + std::to_string(calibrator.views()) + " views");
  const capture::CameraCalibration c = calibrator.calibrate(source->name());
  solve.finish();
  capture::save_calibration(o.out, c);
  std::printf("arfluid calibrate: %d views of %d frames, reprojection error %.3f px; fx %.1f fy %.1f cx %.1f cy %.1f; "
              "wrote %s\n",
              calibrator.views(), seen, c.avg_reprojection_error, c.fx(), c.fy(), c.cx(), c.cy(), o.out.c_str());
  return 0;
}

}  // namespace

void register_calibrate(CLI::App& app, CommandFn& run) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand("calibrate", "Calibrate a camera from ChArUco board views");
  cmd->add_option("--input", o->input,
                  "SRC: camera index, video, image pattern, a folder of images, or synthetic:charuco (the synthetic "
                  "camera filming this board)")
      ->required();
  cmd->add_option("--dictionary", o->board.dictionary, "ArUco dictionary of the board")->capture_default_str();
  cmd->add_option("--squares-x", o->board.squares_x, "chessboard squares across")->capture_default_str()
      ->check(integer_in(2, 100));
  cmd->add_option("--squares-y", o->board.squares_y, "chessboard squares down")->capture_default_str()
      ->check(integer_in(2, 100));
  cmd->add_option("--square-length", o->board.square_length, "square side, metres")->capture_default_str()
      ->check(real_in(0, 1, true));
  cmd->add_option("--marker-length", o->board.marker_length, "marker side, metres")->capture_default_str()
      ->check(real_in(0, 1, true));
  cmd->add_option("--out", o->out, "calibration file to write (.yaml or .json)")->required()->check(non_empty_path());
  cmd->add_option("--views", o->views, "views to collect from a live camera (other inputs: every frame)")
      ->capture_default_str()
      ->check(integer_in(4, 500))
      ->each([o](const std::string&) { o->views_given = true; });
  cmd->add_option("--min-corners", o->min_corners, "corners a view needs to be used")->capture_default_str()
      ->check(integer_in(6, 10000));
  cmd->callback([o, &run] { run = [o] { return run_calibrate(*o); }; });
}

}  // namespace arfluid::app
