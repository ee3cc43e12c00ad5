// Renderer throughput and latency at the load (render/bench_frame.hpp):
// 1280x720, a closed liquid mesh of ~200 000 triangles (a wavy block filling
// the tank), a solid, the tank and the overlay, over a camera image — on
// whatever Vulkan device there is (lavapipe on CI's 2 cores).
//
//   BM_Frame/pipelined   frames as the live loop renders them (2 in flight):
//                        frames/s, CPU upload and draw time per frame
//   BM_Frame/serial      each frame waited for: exact submit-to-present time
//   BM_FrameWindow       the same into a GLFW window (vsync off); needs a
//                        display (run under xvfb-run)
// Counters are means over the benchmark's frames, in milliseconds (page_faults:
// a count per frame; process_cpu_ms: all threads, ours and the driver's).
#include <cstdlib>
#include <memory>


#include <benchmark/benchmark.h>

#include "render/bench_frame.hpp"
#include "render/renderer.hpp"
#include "render/window.hpp"
#include "runtime/machine.hpp"

namespace arfluid::render {
namespace {

const BenchFrame& load() {
  static const BenchFrame l;
  return l;
}

void report(benchmark::State& state, const FrameTiming& sum, std::int64_t frames) {
  const double n = static_cast<double>(std::max<std::int64_t>(frames, 1));
  state.counters["upload_ms"] = sum.upload_ns * 1e-6 / n;
  state.counters["draw_ms"] = sum.draw_ns * 1e-6 / n;
  state.counters["submit_to_present_ms"] = sum.submit_to_present_ns * 1e-6 / n;
  state.counters["fps"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(load().liquid.indices.size() / 3);
}

void run_frames(benchmark::State& state, Renderer& renderer, bool serial, Window* window) {
  const FrameInputs in = load().inputs();
  for (int i = 0; i < 5; ++i) renderer.render(in);  // warm up: buffers grown, pipelines hot
  renderer.finish();
  FrameTiming sum;
  std::int64_t frames = 0, completed = 0;
  const std::int64_t cpu0_ns = process_cpu_ns(), faults0 = process_page_faults();
  for (auto _ : state) {
    if (window) window->poll_events();
    renderer.render(in);
    FrameTiming t = serial ? renderer.finish() : renderer.last_timing();
    sum.upload_ns += t.upload_ns;
    sum.draw_ns += t.draw_ns;
    if (t.submit_to_present_ns > 0) {
      sum.submit_to_present_ns += t.submit_to_present_ns;
      ++completed;
    }
    ++frames;
  }
  renderer.finish();
  const double n = static_cast<double>(std::max<std::int64_t>(frames, 1));
  state.counters["process_cpu_ms"] = (process_cpu_ns() - cpu0_ns) * 1e-6 / n;
  state.counters["page_faults"] = static_cast<double>(process_page_faults() - faults0) / n;
  report(state, {sum.upload_ns, sum.draw_ns, 0}, frames);
  state.counters["submit_to_present_ms"] = completed ? sum.submit_to_present_ns * 1e-6 / completed : 0.0;
}

void BM_Frame(benchmark::State& state) {
  const bool serial = state.range(0) != 0;
  RendererConfig cfg;
  cfg.validation = Validation::kOff;
  cfg.read_back = false;  // as in window mode: nothing comes back to the CPU
  Renderer renderer(load().calib, cfg);
  run_frames(state, renderer, serial, nullptr);
  state.SetLabel(std::string(serial ? "serial" : "pipelined") + " " + renderer.context().properties().deviceName);
}
BENCHMARK(BM_Frame)->Arg(0)->Arg(1)->ArgName("serial")->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// Where the time goes: 0 camera image only, 1 + liquid, 2 + solid and tank,
// 3 + overlay (the full frame of BM_Frame). Serial, so each row is one frame's latency.
void BM_Layers(benchmark::State& state) {
  RendererConfig cfg;
  cfg.validation = Validation::kOff;
  cfg.read_back = false;
  Renderer renderer(load().calib, cfg);
  FrameInputs in = load().inputs();
  const int layers = static_cast<int>(state.range(0));
  if (layers < 1) in.liquid = {};
  if (layers < 2) {
    in.solids = {};
    in.tank.reset();
  }
  if (layers < 3) in.overlay = {};
  for (int i = 0; i < 3; ++i) renderer.render(in);
  renderer.finish();
  std::int64_t frames = 0;
  const std::int64_t cpu0_ns = process_cpu_ns(), faults0 = process_page_faults();
  for (auto _ : state) {
    renderer.render(in);
    renderer.finish();
    ++frames;
  }
  const double n = static_cast<double>(std::max<std::int64_t>(frames, 1));
  state.counters["process_cpu_ms"] = (process_cpu_ns() - cpu0_ns) * 1e-6 / n;
  state.counters["page_faults"] = static_cast<double>(process_page_faults() - faults0) / n;
}
BENCHMARK(BM_Layers)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_FrameReadBack(benchmark::State& state) {
  // Offscreen output: every frame also copied to host memory (then encoded by the caller).
  RendererConfig cfg;
  cfg.validation = Validation::kOff;
  cfg.read_back = true;
  Renderer renderer(load().calib, cfg);
  run_frames(state, renderer, false, nullptr);
}
BENCHMARK(BM_FrameReadBack)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

void BM_FrameWindow(benchmark::State& state) {
  if (!std::getenv("DISPLAY")) {
    state.SkipWithError("no DISPLAY: run under xvfb-run");
    return;
  }
  Window window(1280, 720, "arfluid render_bench");
  RendererConfig cfg;
  cfg.validation = Validation::kOff;
  cfg.read_back = false;
  cfg.vsync = false;
  Renderer renderer(load().calib, cfg, &window);
  run_frames(state, renderer, false, &window);
}
BENCHMARK(BM_FrameWindow)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace
}  // namespace arfluid::render

BENCHMARK_MAIN();
