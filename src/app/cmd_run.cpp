// `arfluid run` (and `arfluid` with no arguments): the live AR application.
//
//   arfluid run [--input SRC] [--calib F] [--markers F] [--scene F]
//               [--headless --out DIR] [--overlay] [--realtime] [--duration S]
//               [--trace F.json] [--backend cpu|cuda|auto] [--mesh-thread on|off|auto]
//               [--width W --height H --fps F] [--sim-threads N]
//
// Everything is read and checked before a thread starts (one line naming the
// option or file and the fault, exit 2). The pipeline itself is
// src/live/live_pipeline.hpp; this file parses, opens, starts, prints a status
// line each second and a summary at the end. Ctrl-C (SIGINT/SIGTERM) stops
// cleanly: frames in flight are drained, every file written is complete.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>


#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/printed_numbers.hpp"
#include "app/out_dir.hpp"
#include "app/source_requests.hpp"
#include "app/stop_signal.hpp"
#include "live/thread_budget.hpp"
#include "capture/synthetic_camera.hpp"
#include "live/headless_output.hpp"
#include "live/live_pipeline.hpp"
#include "live/profile.hpp"
#include "render/window.hpp"
#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"
#include "sim/backend_choice.hpp"
#include "sim/scene_file.hpp"

namespace arfluid::app {

namespace {

struct RunOptions {
  std::string input = "synthetic", calib, markers, scene = ARFLUID_SOURCE_DIR "/calib/scenes/tank_ball.yaml";
  std::string out, trace, profile, backend = "auto", mesh_thread = "auto";
  bool headless = false, overlay = false, realtime = false, overwrite = false;
  double duration_s = 0, fps = 0, reconnect_s = 0;
  int width = 0, height = 0, sim_threads = 1;
  long long synthetic_frames = 300;  // synthetic source without --duration (< 0: endless)
  bool window_realtime = false;      // the demo in a window runs in real time
  bool frames_given = false;         // --frames on the command line
};

struct RunControls {
  bool paused, wireframe, axes, overlay;
};

// In a window, `v` starts and stops recording what is shown into a new folder
// RECORD_DIR/record_NNN (frames, frames.csv; no video: a live run's frames come
// at the camera's pace, not a fixed rate). The render thread opens and closes
// the output itself, so nothing is shared but the request.
class RecordingSink final : public live::FrameSink {
 public:
  RecordingSink(std::string parent, cv::Size size) : parent_(std::move(parent)), size_(size) {}
  void toggle() { wanted_.store(!wanted_.load()); }
  bool recording() const { return wanted_.load(); }
  void on_frame(const live::FrameRecord& r, const cv::Mat& camera, const cv::Mat* rendered) override {
    const bool want = wanted_.load(std::memory_order_relaxed);
    if (want && !out_) {
      namespace fs = std::filesystem;
      std::string dir;
      do {
        char name[32];
        std::snprintf(name, sizeof name, "record_%03d", next_++);
        dir = (fs::path(parent_) / name).string();
      } while (fs::exists(dir));
      out_ = std::make_unique<live::HeadlessOutput>(dir, size_, 0.0);
      std::printf("recording into %s\n", dir.c_str());
    } else if (!want && out_) {
      out_->close();  // the frames still queued written first
      out_->rethrow_write_error();
      std::printf("recorded %ld frames into %s\n", out_->frames(), out_->directory().c_str());
      out_.reset();
    }
    if (out_) out_->on_frame(r, camera, rendered);
  }

 private:
  std::string parent_;
  cv::Size size_;
  std::atomic<bool> wanted_{false};
  std::unique_ptr<live::HeadlessOutput> out_;  // render thread only
  int next_ = 0;
};

bool run_owns(const std::string& name) {
  return numbered_name(name, "frame_", ".png") || name == "frames.csv" || name == "run.mp4";
}

unsigned long long u(std::uint64_t v) { return static_cast<unsigned long long>(v); }

void print_status(const live::LiveReport& r, const live::LiveReport& before, std::int64_t start_ns) {
  const double dt = ns_to_s(r.t_ns - before.t_ns);
  const auto lat = r.grab_to_render - before.grab_to_render;
  const auto age = r.pose_age - before.pose_age;
  std::printf(
      "t=%5.1fs  captured %llu  tracked %llu  rendered %llu (%.1f/s)  dropped: camera %llu capture->pose %llu "
      "pose->render %llu | sim %llu steps (%.1f/s) late %llu skipped %llu | capture->render p50 %.1f ms p99 %.1f ms"
      " | pose age p50 %.1f ms | board %s, tool %s\n",
      ns_to_s(r.t_ns - start_ns), u(r.captured), u(r.tracked), u(r.rendered),
      dt > 0 ? static_cast<double>(r.rendered - before.rendered) / dt : 0.0, u(r.camera_dropped),
      u(r.dropped_capture_pose), u(r.dropped_pose_render), u(r.sim_steps),
      dt > 0 ? static_cast<double>(r.sim_steps - before.sim_steps) / dt : 0.0, u(r.sim_late), u(r.sim_skipped),
      ms(lat.quantile(0.5)), ms(lat.quantile(0.99)), ms(age.quantile(0.5)),
      r.camera_held ? "LOST (last pose held)" : "ok", live::to_string(r.tool_phase));
  std::fflush(stdout);
}

void print_summary(const live::LiveReport& r, double wall_s, bool realtime) {
  std::printf(
      "summary: %.2f s (%s); frames captured %llu, tracked %llu (board in %llu, tool in %llu), rendered %llu; "
      "dropped: camera %llu, capture->pose %llu, pose->render %llu, unaccounted %llu\n"
      "  sim: %llu steps, late %llu, skipped %llu, on time %.2f%%; surfaces %llu (%llu never drawn%s); "
      "max particles inside a solid or outside the tank %llu%s\n"
      "  capture->render latency: p50 %.2f ms, p99 %.2f ms, max %.2f ms over %llu frames; "
      "pose age at render: p50 %.2f ms, p99 %.2f ms\n",
      wall_s, realtime ? "real time" : "lock-step on media time", u(r.captured), u(r.tracked), u(r.world_found),
      u(r.tool_found), u(r.rendered), u(r.camera_dropped), u(r.dropped_capture_pose), u(r.dropped_pose_render),
      u(r.unaccounted()), u(r.sim_steps), u(r.sim_late), u(r.sim_skipped),
      r.sim_steps > 0 ? 100.0 * (1.0 - static_cast<double>(r.sim_late + r.sim_skipped) /
                                           static_cast<double>(r.sim_steps + r.sim_skipped))
                      : 100.0,
      u(r.meshes), u(r.meshes_unseen), r.mesh_thread ? ", built on the mesh thread" : "", u(r.max_penetrations), r.nan ? "; STOPPED ON A NaN" : "",
      ms(r.grab_to_render.quantile(0.5)), ms(r.grab_to_render.quantile(0.99)), ms(r.grab_to_render.quantile(1.0)),
      u(r.grab_to_render.total), ms(r.pose_age.quantile(0.5)), ms(r.pose_age.quantile(0.99)));
}

// Keys of the window: p pause, r reset, n next scene, w wireframe, a axes, s status text, v record, q quit.
void handle_keys(render::Window& window, live::LivePipeline& pipeline, RunControls& c, RecordingSink& recording) {
  for (const unsigned int key : window.take_typed()) {
    switch (key) {
      case 'p': pipeline.set_paused(c.paused = !c.paused); break;
      case 'r': pipeline.request_reset(); break;
      case 'n': pipeline.request_next_scene(); break;
      case 'v': recording.toggle(); break;
      case 'w': pipeline.set_wireframe(c.wireframe = !c.wireframe); break;
      case 'a': pipeline.set_axes(c.axes = !c.axes); break;
      case 's': pipeline.set_overlay(c.overlay = !c.overlay); break;
      case 'q': window.request_close(); break;
      default: break;
    }
  }
}

int run_live(const RunOptions& o) {
  if (o.headless && o.out.empty()) throw InputError("--headless", "needs --out DIR for the frames");
  if (!o.trace.empty()) check_output_path(o.trace, "the trace (--trace)");
  if (!o.profile.empty()) check_output_path(o.profile, "the profile (--profile)");
  check_source_requests(o.input, o.width, o.height, o.fps);

  live::apply_thread_budget();
  const bool synthetic = o.input.rfind("synthetic", 0) == 0;
  live::LiveOptions lo;
  lo.markers = o.markers.empty() ? capture::default_marker_layout() : capture::load_markers(o.markers);
  lo.scene = sim::load_scene(o.scene);
  lo.scene_name = o.scene;
  lo.sim_backend = o.backend;
  lo.mesh_thread = o.mesh_thread == "on"    ? live::LiveOptions::MeshThread::kOn
                   : o.mesh_thread == "off" ? live::LiveOptions::MeshThread::kOff
                                            : live::LiveOptions::MeshThread::kAuto;
  const sim::BackendPick backend = sim::pick_backend(o.backend, lo.scene);
  if (!backend.note.empty()) std::fprintf(stderr, "arfluid: run: %s\n", backend.note.c_str());
  capture::SourceOptions so;
  so.spec = o.input;
  so.fps = o.fps;
  so.width = o.width;
  so.height = o.height;
  so.markers = lo.markers;
  const double source_fps = o.fps > 0 ? o.fps : 30.0;
  if (o.frames_given && !synthetic) throw InputError("--frames", "applies only to the synthetic source (use --duration)");
  if (o.frames_given && o.duration_s > 0) throw InputError("--frames", "and --duration both set the run's length; give one");
  if (synthetic) so.frames = o.duration_s > 0 ? std::llround(o.duration_s * source_fps) : o.synthetic_frames;
  if (o.calib.empty() && !synthetic)
    throw InputError("--calib", "a calibration file is needed for " + o.input + " (see calib/ or `arfluid calibrate`)");
  auto source = capture::open_source(so);
  lo.calib = o.calib.empty() ? capture::synthetic_calibration(source->frame_size().width, source->frame_size().height)
                             : capture::load_calibration(o.calib);
  capture::check_image_size(lo.calib, source->frame_size().width, source->frame_size().height,
                            (o.calib.empty() ? std::string("synthetic calibration") : o.calib) + " (for " +
                                source->name() + ")");
  // A window is watched by a person: real time, as a camera would be.
  lo.realtime = o.realtime || source->live() || o.window_realtime;
  if (!lo.realtime && !synthetic && o.duration_s > 0) lo.max_frames = std::llround(o.duration_s * source->fps());
  lo.sim_threads = o.sim_threads;
  lo.overlay = o.overlay;
  if (o.reconnect_s > 0) {
    lo.reopen = [so] { return capture::open_source(so); };
    lo.reconnect_wait_ns = s_to_ns(o.reconnect_s);
  }

  std::unique_ptr<render::Window> window;
  if (!o.headless) {
    try {
      window = std::make_unique<render::Window>(lo.calib.image_width, lo.calib.image_height, "arfluid");
    } catch (const render::WindowUnavailable& e) {
      if (o.out.empty()) throw InputError("arfluid run", std::string(e.what()) + "; use --headless --out DIR");
      std::printf("arfluid run: %s; running headless into %s\n", e.what(), o.out.c_str());
    }
  }
  lo.window = window.get();
  std::unique_ptr<live::HeadlessOutput> output;
  std::unique_ptr<RecordingSink> recording;
  const cv::Size frame_size(lo.calib.image_width, lo.calib.image_height);
  if (!window) {
    const int removed = prepare_out_dir(o.out, o.overwrite, run_owns);
    if (removed > 0) std::printf("arfluid run: --overwrite: removed %d files of an earlier run from %s\n", removed, o.out.c_str());
    output = std::make_unique<live::HeadlessOutput>(o.out, frame_size, lo.realtime ? 0.0 : source->fps());
  } else {
    recording = std::make_unique<RecordingSink>(o.out.empty() ? std::string("arfluid-out") : o.out, frame_size);
    // `n` cycles through the other scenes beside the one given.
    namespace fs = std::filesystem;
    std::error_code ec;
    std::vector<std::string> others;
    for (const auto& e : fs::directory_iterator(fs::absolute(o.scene).parent_path(), ec)) {
      if (e.path().extension() == ".yaml" && !fs::equivalent(e.path(), o.scene, ec)) others.push_back(e.path().string());
    }
    std::sort(others.begin(), others.end());
    for (const std::string& f : others) lo.more_scenes.emplace_back(sim::load_scene(f), f);
  }
  Tracer tracer;
  lo.tracer = o.trace.empty() ? nullptr : &tracer;
  const std::string source_name = source->name();
  const double fps = source->fps();
  const bool realtime = lo.realtime;
  const double rate = lo.scene.rate;
  live::FrameSink* sink = output ? static_cast<live::FrameSink*>(output.get()) : recording.get();
  live::LivePipeline pipeline(std::move(source), std::move(lo), sink);

  std::printf("arfluid run: %s at %.1f fps (%dx%d) -> pose -> sim (%s, %.0f Hz, cpu) -> %s; %s%s\n",
              source_name.c_str(), fps, pipeline.source().frame_size().width, pipeline.source().frame_size().height,
              o.scene.c_str(), rate, window ? "window" : ("frames in " + o.out).c_str(),
              realtime ? "real time" : "lock-step on media time (every frame rendered)",
              o.duration_s > 0 ? (", " + number(o.duration_s) + " s").c_str() : "");
  std::fflush(stdout);
  const StopPolling polling;

  RunControls controls{false, false, false, o.overlay};
  const std::int64_t start_ns = now_ns();
  const std::int64_t end_ns = realtime && o.duration_s > 0 ? start_ns + s_to_ns(o.duration_s) : INT64_MAX;
  pipeline.start();
  if (realtime) live::favour_simulation(pipeline.sim_thread_id());
  live::LiveReport last = pipeline.report();
  std::int64_t next_print = start_ns + 1'000'000'000;
  std::string stop_reason;
  while (true) {
    if (stop_requested()) stop_reason = std::string("stopped by ") + stop_signal_name();
    else if (pipeline.failed()) stop_reason = "a stage failed";
    else if (pipeline.finished()) stop_reason = pipeline.report().end_reason;
    else if (now_ns() >= end_ns) stop_reason = "duration reached";
    else if (window && window->should_close()) stop_reason = "window closed";
    if (!stop_reason.empty()) break;
    if (window) {
      window->poll_events();
      handle_keys(*window, pipeline, controls, *recording);
    }
    if (now_ns() >= next_print) {
      const live::LiveReport r = pipeline.report();
      print_status(r, last, start_ns);
      last = r;
      next_print += 1'000'000'000;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(window ? 5 : 10));
  }
  pipeline.stop();
  const double wall_s = ns_to_s(now_ns() - start_ns);
  const std::string video = output ? output->video_path() : std::string();
  std::string output_error;  // a video the disk cut short: said after the summary, exit 2
  if (output) {
    try {
      output->close();
    } catch (const InputError& e) {
      output_error = e.what();
    }
  }
  if (!o.trace.empty()) {
    tracer.write_chrome_json(o.trace);
    std::printf("trace: %s\n", o.trace.c_str());
  }
  const live::LiveReport r = pipeline.report();
  print_summary(r, wall_s, realtime);
  if (r.reconnects > 0) std::printf("  source reopened %llu times (last lost: %s)\n", u(r.reconnects), r.last_loss.c_str());
  if (!o.profile.empty()) {
    const live::ProfileContext pc{source_name, o.scene, pipeline.source().frame_size().width,
                                  pipeline.source().frame_size().height, fps, realtime, wall_s};
    std::fputs(live::profile_table(r, pc).c_str(), stdout);
    write_file_atomically(o.profile, live::profile_json(r, pc), "the profile");
    std::printf("profile: %s\n", o.profile.c_str());
  }
  pipeline.rethrow_if_failed();  // a stage's fault first: a video cut short by it is its consequence
  if (output) output->rethrow_write_error();  // a frame's write that failed among the last queued
  if (!output_error.empty()) {
    std::fflush(stdout);
    std::fprintf(stderr, "arfluid: %s; the %ld PNGs and frames.csv in %s are complete\n", output_error.c_str(),
                 output->frames(), o.out.c_str());
    return kExitInputError;
  }
  if (output) {
    std::printf("frames: %ld PNGs in %s%s%s (%s)\n", output->frames(), o.out.c_str(), video.empty() ? "" : ", video ",
                video.c_str(), stop_reason.c_str());
  } else {
    std::printf("stopped: %s\n", stop_reason.c_str());
  }
  return r.nan ? 1 : 0;
}

// The options of `run`, also taken by `demo` (which starts from other defaults).
void add_run_options(CLI::App& cmd, RunOptions& o) {
  cmd.add_option("--input", o.input, "SRC: camera index, video file, image pattern (frames/%04d.png), folder, "
                                       "or synthetic[:default|still|fast|hidden|stir|far]")
      ->capture_default_str();
  cmd.add_option("--calib", o.calib, "Camera calibration (YAML/JSON); default for synthetic: its exact one")
      ->check(non_empty_path());
  cmd.add_option("--markers", o.markers, "Markers file (default: the layout of calib/markers.yaml)")
      ->check(non_empty_path());
  cmd.add_option("--scene", o.scene, "Scene file")->capture_default_str()->check(non_empty_path());
  cmd.add_flag("--headless", o.headless, "No window: render offscreen into --out DIR");
  cmd.add_option("--out", o.out, "Headless output folder: frame_NNNNNN.png, frames.csv, run.mp4 (offline runs); "
                                 "refused when not empty, unless --overwrite")
      ->check(non_empty_path());
  cmd.add_flag("--overwrite", o.overwrite,
               "Use a non-empty --out: first remove the frame_*.png, frames.csv and run.mp4 an earlier run left there");
  cmd.add_flag("--overlay", o.overlay, "Draw the status text into the frames");
  cmd.add_flag("--realtime", o.realtime, "Pace files and the synthetic camera to their fps, dropping frames as a camera would");
  cmd.add_option("--duration", o.duration_s, "Seconds to run (media seconds for offline runs); 0: until the source ends or Ctrl-C")
      ->capture_default_str()
      ->check(real_in(0, 1e7));
  cmd.add_option("--frames", o.synthetic_frames, "Synthetic source: frames to show without --duration (-1: endless)")
      ->capture_default_str()
      ->check(integer_in(-1, 1'000'000'000))
      ->each([&o](const std::string&) { o.frames_given = true; });
  cmd.add_option("--trace", o.trace, "Write a Chrome Trace Event JSON file (Perfetto, chrome://tracing)")
      ->check(non_empty_path());
  cmd.add_option("--profile", o.profile, "Print the latency profile at the end and write it as JSON (profiling/report.py)")
      ->check(non_empty_path());
  cmd.add_option("--backend", o.backend, "Simulation backend: cpu, cuda or auto (auto: cuda when present)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cpu", "cuda", "auto"}));
  cmd.add_option("--mesh-thread", o.mesh_thread,
                 "Real time: build the surface on its own thread, a step behind the simulation (on, off; auto: on "
                 "when the simulation runs on CUDA)")
      ->capture_default_str()
      ->check(CLI::IsMember({"on", "off", "auto"}));
  cmd.add_option("--width", o.width, "Camera / synthetic width request (synthetic default 1280; refused for files)")
      ->check(integer_in(64, 8192));
  cmd.add_option("--height", o.height, "Camera / synthetic height request (synthetic default 720; refused for files)")
      ->check(integer_in(64, 8192));
  cmd.add_option("--fps", o.fps, "Camera request, image-sequence rate, synthetic rate (default 30); refused for a video")
      ->check(real_in(0, 1000, true));
  cmd.add_option("--sim-threads", o.sim_threads, "Threads of the simulation's team")->capture_default_str()
      ->check(integer_in(1, 64));
  cmd.add_option("--reconnect", o.reconnect_s,
                 "A source that fails or ends (a camera unplugged) is reopened every S seconds until it is back; 0: the run stops")
      ->capture_default_str()
      ->check(real_in(0, 3600));
}

// `demo` and `arfluid` alone: the synthetic camera with the overlay on; with a
// display a window in real time until it is closed, without one 10 s
// headless into ./arfluid-out/ (PNGs, frames.csv and an MP4).
RunOptions demo_defaults() {
  RunOptions o;
  o.out = "arfluid-out";
  o.overwrite = true;  // the demo's own folder: each demo replaces the last one's frames
  o.overlay = true;
  const bool display = std::getenv("DISPLAY") != nullptr || std::getenv("WAYLAND_DISPLAY") != nullptr;
  o.synthetic_frames = display ? -1 : 300;
  o.window_realtime = display;
  return o;
}

}  // namespace

void register_run(CLI::App& app, CommandFn& run) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "The live AR application: camera -> tracking -> simulation -> rendering");
  add_run_options(*cmd, *o);
  cmd->callback([o, &run] { run = [o] { return run_live(*o); }; });

  auto d = std::make_shared<RunOptions>(demo_defaults());
  CLI::App* demo = app.add_subcommand("demo", "The live demo (what `arfluid` alone runs): `run` on the synthetic camera, overlay on");
  add_run_options(*demo, *d);
  demo->callback([d, &run] { run = [d] { return run_live(*d); }; });
}

int run_default_demo() { return run_live(demo_defaults()); }

}  // namespace arfluid::app
