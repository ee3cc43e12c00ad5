// `arfluid track`: tracking alone — every input frame through detection, flip
// resolution and the filters, one row of the poses CSV per frame (docs/formats.md).
//
// Each CSV row is written whole, so a source that fails mid-run (a camera that
// stops, a truncated video) or a full disk leaves it complete up to the last
// good frame before the error is reported (exit 2). Ctrl-C (SIGINT/SIGTERM)
// stops cleanly after the frame in hand (app/stop_signal.hpp), exit 0.
#include <cmath>
#include <cstdio>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/progress.hpp"
#include "app/source_requests.hpp"
#include "app/stop_signal.hpp"
#include "capture/calibration.hpp"
#include "capture/frame_source.hpp"
#include "capture/markers.hpp"
#include "capture/synthetic_camera.hpp"
#include "runtime/errors.hpp"
#include "tracking/poses_csv.hpp"
#include "tracking/tracker.hpp"

namespace arfluid::app {

namespace {

struct TrackOptions {
  std::string input = "synthetic", calib, markers, out;
  double fps = 0, duration_s = 0;
  long long frames = -1;
  int width = 0, height = 0;
  double noise = -1, blur = 0, exposure_s = -1;
};

int run_track(const TrackOptions& o) {
  const bool synthetic = o.input.rfind("synthetic", 0) == 0;
  check_source_requests(o.input, o.width, o.height, o.fps);
  capture::MarkerLayout layout = o.markers.empty() ? capture::default_marker_layout() : capture::load_markers(o.markers);
  if (!synthetic && (o.noise >= 0 || o.blur > 0 || o.exposure_s >= 0))
    throw InputError(o.noise >= 0 ? "--noise" : o.blur > 0 ? "--blur" : "--exposure",
                     "applies only to the synthetic source, not " + o.input);
  if (o.frames >= 0 && o.duration_s > 0) throw InputError("--frames", "and --duration both set the run's length; give one");
  if (o.calib.empty() && !synthetic)
    throw InputError("--calib", "a calibration file is needed for " + o.input + " (see calib/ or `arfluid calibrate`)");

  capture::SourceOptions so;
  so.spec = o.input;
  so.fps = o.fps;
  so.width = o.width;
  so.height = o.height;
  so.noise_sigma = o.noise;
  so.blur_sigma = o.blur;
  so.exposure_s = o.exposure_s;
  so.markers = layout;
  // The synthetic camera films through a given calibration of its size, distortion
  // included (one of another size is refused below, as for any source).
  if (synthetic && !o.calib.empty()) {
    capture::CameraCalibration c = capture::load_calibration(o.calib);
    if (c.image_width == (o.width > 0 ? o.width : 1280) && c.image_height == (o.height > 0 ? o.height : 720))
      so.calibration = std::move(c);
  }
  if (synthetic) {
    const double fps = o.fps > 0 ? o.fps : 30.0;
    so.frames = o.frames >= 0 ? o.frames : o.duration_s > 0 ? static_cast<long long>(std::lround(o.duration_s * fps)) : 300;
  }
  auto source = capture::open_source(so);
  const capture::CameraCalibration calib = o.calib.empty()
                                               ? capture::synthetic_calibration(source->frame_size().width,
                                                                                source->frame_size().height)
                                               : capture::load_calibration(o.calib);
  const std::string calib_name = o.calib.empty() ? "synthetic calibration" : o.calib;
  capture::check_image_size(calib, source->frame_size().width, source->frame_size().height,
                            calib_name + " (for " + source->name() + ")");

  tracking::TrackerParams params;
  if (o.exposure_s >= 0) params.exposure_s = o.exposure_s;  // the tracker's blur estimate knows the exposure
  tracking::Tracker tracker(calib, layout, params);
  tracking::PosesCsvWriter csv(o.out);
  long long limit = !synthetic && o.frames >= 0 ? o.frames : -1;
  if (!synthetic && o.duration_s > 0) limit = static_cast<long long>(std::lround(o.duration_s * source->fps()));
  const StopPolling polling;
  Progress progress("track", "frame", synthetic ? so.frames : limit);
  long world = 0, tool = 0;
  std::string why = "";
  while (!stop_requested() && (limit < 0 || csv.rows() < limit)) {
    auto frame = source->grab();
    if (!frame) {
      why = source->end_reason();
      break;
    }
    capture::check_image_size(calib, frame->value.bgr.cols, frame->value.bgr.rows,
                              source->name() + " frame " + std::to_string(frame->frame_id));
    const tracking::TrackedFrame t = tracker.process(frame->frame_id, frame->value.media_ns, frame->value.bgr);
    csv.write(t, ns_to_s(frame->value.media_ns));
    world += t.world_found;
    tool += t.tool_found;
    progress.update(csv.rows());
  }
  progress.finish();
  csv.close();
  if (why.empty()) why = stop_requested() ? std::string("stopped by ") + stop_signal_name() : "frame limit reached";
  std::printf("arfluid track: %ld frames from %s (%s): world board in %ld, tool in %ld; wrote %s\n", csv.rows(),
              source->name().c_str(), why.c_str(), world, tool, o.out.c_str());
  return 0;
}

}  // namespace

void register_track(CLI::App& app, CommandFn& run) {
  auto o = std::make_shared<TrackOptions>();
  CLI::App* cmd = app.add_subcommand("track", "Track the world board and the tool; write the poses CSV");
  cmd->add_option("--input", o->input, "SRC: camera index, video file, image pattern (frames/%04d.png), folder, "
                                       "or synthetic[:default|still|fast|hidden|stir|far|charuco]")
      ->capture_default_str();
  cmd->add_option("--calib", o->calib, "camera calibration (YAML/JSON); default for synthetic: its exact one");
  cmd->add_option("--markers", o->markers, "markers file (default: the layout of calib/markers.yaml)");
  cmd->add_option("--out", o->out, "poses CSV to write")->required()->check(non_empty_path());
  cmd->add_option("--fps", o->fps, "frame rate of an image sequence (default 30), or requested of a camera; refused for a video")
      ->check(real_in(0, 1000, true));
  cmd->add_option("--frames", o->frames, "stop after N frames (default: all; synthetic: 300, i.e. 10 s at 30 fps)")
      ->check(integer_in(0, 1'000'000'000));
  cmd->add_option("--duration", o->duration_s, "stop after S seconds of input (default: at the source's end)")
      ->check(real_in(0, 1e7, true));
  cmd->add_option("--width", o->width, "camera / synthetic width request (default: the camera's own; synthetic 1280); refused for files")
      ->check(integer_in(64, 8192));
  cmd->add_option("--height", o->height, "camera / synthetic height request (default: the camera's own; synthetic 720); refused for files")
      ->check(integer_in(64, 8192));
  cmd->add_option("--noise", o->noise, "synthetic image noise, grey levels (default 1)")->check(real_in(0, 255));
  cmd->add_option("--blur", o->blur, "synthetic Gaussian blur, pixels (0: none)")->capture_default_str()
      ->check(real_in(0, 50));
  cmd->add_option("--exposure", o->exposure_s, "synthetic exposure time, s: motion blur (default 1/60; 0: none)")
      ->check(real_in(0, 1));
  cmd->callback([o, &run] { run = [o] { return run_track(*o); }; });
}

}  // namespace arfluid::app
