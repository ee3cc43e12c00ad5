// `arfluid bench render`: the renderer at the load (render/bench_frame.hpp:
// 1280x720, a closed 200 700-triangle liquid, a solid, the tank, the overlay,
// over a camera image uploaded every frame), in the frame loop of
// render_bench's BM_Frame: offscreen, nothing read back, validation off.
// Two runs: pipelined (2 frames in flight, as the live loop renders) for
// frames/s, and serial (each frame waited for) for the exact submit-to-present
// time. Prints the machine and device, then per run the frames/s and the
// medians of CPU upload, CPU draw (record + submit) and submit-to-present, the
// process CPU time per frame (all threads, the driver's included) and page faults.
// SIGINT/SIGTERM stop it after the frame in hand: the run in hand gets a row
// of the frames timed so far, the exit is 128 + the signal.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "app/commands.hpp"
#include "app/number_options.hpp"
#include "app/stop_signal.hpp"
#include "render/bench_frame.hpp"
#include "render/renderer.hpp"
#include "runtime/machine.hpp"

namespace arfluid::app {

namespace {

struct BenchRenderOptions {
  int frames = 200;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// One run of `frames` timed frames after 5 warm-ups (buffers grown, pipelines
// hot), fewer when stopped (its row then says how many); returns the frames
// timed and sets `device` to the device's name.
int run_frames(const render::BenchFrame& load, int frames, bool serial, std::string& device) {
  render::RendererConfig cfg;
  cfg.validation = render::Validation::kOff;
  cfg.read_back = false;  // as in window mode: nothing comes back to the CPU
  render::Renderer renderer(load.calib, cfg);
  device = renderer.context().properties().deviceName;
  const render::FrameInputs in = load.inputs();
  for (int i = 0; i < 5; ++i) renderer.render(in);
  renderer.finish();

  std::vector<double> upload_ms, draw_ms, present_ms;
  const std::int64_t cpu0_ns = process_cpu_ns(), faults0 = process_page_faults();
  const auto t0 = std::chrono::steady_clock::now();
  int done = 0;
  for (; done < frames && !stop_requested(); ++done) {
    renderer.render(in);
    // Pipelined, the timing is that of the newest completed frame (two back): one per frame all the same.
    const render::FrameTiming t = serial ? renderer.finish() : renderer.last_timing();
    upload_ms.push_back(t.upload_ns * 1e-6);
    draw_ms.push_back(t.draw_ns * 1e-6);
    if (t.submit_to_present_ns > 0) present_ms.push_back(t.submit_to_present_ns * 1e-6);
  }
  renderer.finish();
  if (done == 0) return 0;  // stopped in the warm-ups: no row
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%-9s %7d %8.1f %10.2f ms %8.2f ms %14.1f ms %12.1f ms %12.0f\n", serial ? "serial" : "pipelined",
              done, done / wall_s, median(upload_ms), median(draw_ms), median(present_ms),
              (process_cpu_ns() - cpu0_ns) * 1e-6 / done, static_cast<double>(process_page_faults() - faults0) / done);
  std::fflush(stdout);
  return done;
}

int run_bench_render(const BenchRenderOptions& o) {
  const render::BenchFrame load;
  std::printf("arfluid bench render: %s, nproc %u, load average %.2f\n", cpu_model().c_str(),
              std::thread::hardware_concurrency(), load_average());
  std::printf("%dx%d, liquid %zu triangles, a solid, the tank and the overlay over a camera image; medians per frame\n",
              load.calib.image_width, load.calib.image_height, load.liquid.indices.size() / 3);
  std::printf("%-9s %7s %8s %13s %11s %17s %15s %12s\n", "mode", "frames", "fps", "upload", "draw",
              "submit-to-present", "process cpu", "page faults");
  std::fflush(stdout);
  const StopPolling polling;
  std::string device;
  const int pipelined = run_frames(load, o.frames, false, device);
  const int serial = stop_requested() ? 0 : run_frames(load, o.frames, true, device);
  std::printf("device: %s\n", device.c_str());
  if (stop_requested()) {
    return report_stopped("bench render", std::to_string(pipelined) + " of " + std::to_string(o.frames) +
                                              " pipelined and " + std::to_string(serial) + " serial frames");
  }
  std::printf("target: at least 30 fps pipelined on 2 cores (lavapipe); upload and draw are our CPU time, the rest of "
              "process cpu is the driver's\n");
  return 0;
}

}  // namespace

void register_bench_render(CLI::App& bench, CommandFn& run) {
  auto o = std::make_shared<BenchRenderOptions>();
  CLI::App* cmd = bench.add_subcommand("render", "frames/s, upload, draw and submit-to-present at 1280x720 with a "
                                                 "200k-triangle liquid");
  cmd->add_option("--frames", o->frames, "Timed frames per run (pipelined, then serial)")
      ->capture_default_str()
      ->check(integer_in(1, 1000000));
  cmd->callback([o, &run] { run = [o] { return run_bench_render(*o); }; });
}

}  // namespace arfluid::app
