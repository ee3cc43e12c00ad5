// Renderer throughput and latency at the load: 1280x720, a closed
// liquid mesh of ~200 000 triangles (a wavy block filling the tank), a solid, the tank
// and the overlay, over a camera image — on whatever Vulkan device there is
// (lavapipe on CI's 2 cores).
//
//   BM_Frame/pipelined   frames as the live loop renders them (2 in flight):
//                        frames/s, CPU upload and draw time per frame
//   BM_Frame/serial      each frame waited for: exact submit-to-present time
//   BM_FrameWindow       the same into a GLFW window (vsync off); needs a
//                        display (run under xvfb-run)
// Counters are means over the benchmark's frames, in milliseconds.
#include <cmath>
#include <cstdlib>
#include <memory>

#include <sys/resource.h>

#include <benchmark/benchmark.h>

#include "render/renderer.hpp"
#include "render/shapes.hpp"
#include "render/window.hpp"

namespace arfluid::render {
namespace {

capture::CameraCalibration hd_calibration() {
  capture::CameraCalibration c;
  c.image_width = 1280;
  c.image_height = 720;
  c.camera_matrix = cv::Matx33d(1000, 0, 640, 0, 1000, 360, 0, 0, 1);
  c.distortion = {0, 0, 0, 0, 0};
  return c;
}

// The liquid filling the tank as the mesh stage delivers it: a closed surface,
// CCW outward — a wavy top of (n x n) vertices, a flat bottom on the tank floor
// of the same resolution, and four side walls. 4 (n-1)^2 + 8 (n-1) triangles;
// n = 224 gives 200 700.
TriangleMesh liquid_block(int n, float half, float depth) {
  TriangleMesh m;
  const float k = 40.0f, a = 0.004f;
  const auto grid_x = [&](int i) { return -half + 2 * half * i / (n - 1); };
  const std::uint32_t top = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = grid_x(i), y = grid_x(j);
      m.positions.emplace_back(x, y, depth + a * std::sin(k * x) * std::cos(0.7f * k * y));
      const Eigen::Vector3f grad(a * k * std::cos(k * x) * std::cos(0.7f * k * y),
                                 -a * 0.7f * k * std::sin(k * x) * std::sin(0.7f * k * y), 0);
      m.normals.push_back(Eigen::Vector3f(-grad.x(), -grad.y(), 1).normalized());
    }
  const std::uint32_t bottom = static_cast<std::uint32_t>(m.positions.size());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.positions.emplace_back(grid_x(i), grid_x(j), 0.0f);
      m.normals.emplace_back(0.0f, 0.0f, -1.0f);
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::uint32_t a0 = j * n + i, b = a0 + 1, c = a0 + n, d = c + 1;
      m.indices.insert(m.indices.end(), {top + a0, top + b, top + d, top + a0, top + d, top + c});
      m.indices.insert(m.indices.end(), {bottom + a0, bottom + d, bottom + b, bottom + a0, bottom + c, bottom + d});
    }
  // Side walls: one quad per edge cell between the top's rim and the bottom's.
  const auto wall = [&](int i0, int j0, int di, int dj, const Eigen::Vector3f& normal) {
    for (int s = 0; s + 1 < n; ++s) {
      const std::uint32_t p = (j0 + dj * s) * n + (i0 + di * s), q = (j0 + dj * (s + 1)) * n + (i0 + di * (s + 1));
      const std::uint32_t base = static_cast<std::uint32_t>(m.positions.size());
      for (std::uint32_t v : {top + p, top + q, bottom + q, bottom + p}) {
        m.positions.push_back(m.positions[v]);
        m.normals.push_back(normal);
      }
      // Edges walk the rim counter-clockwise seen from above, so (p, q, down) is CCW from outside.
      m.indices.insert(m.indices.end(), {base, base + 3, base + 2, base, base + 2, base + 1});
    }
  };
  wall(0, 0, 1, 0, {0, -1, 0});          // y = -half, walking +x
  wall(n - 1, 0, 0, 1, {1, 0, 0});       // x = +half, walking +y
  wall(n - 1, n - 1, -1, 0, {0, 1, 0});  // y = +half, walking -x
  wall(0, n - 1, 0, -1, {-1, 0, 0});     // x = -half, walking -y
  return m;
}

Pose board_camera() {
  return look_at_camera(Eigen::Vector3d(0.0, -0.32, 0.30), Eigen::Vector3d::Zero());
}

struct Load {
  capture::CameraCalibration calib = hd_calibration();
  TriangleMesh liquid = liquid_block(224, 0.12f, 0.04f);
  cv::Mat camera;
  Solid ball{SolidShape::kSphere, 0.03f, Eigen::Vector3f::Zero(), Pose::Identity()};
  Load() {
    camera.create(calib.image_height, calib.image_width, CV_8UC3);
    cv::randu(camera, cv::Scalar::all(0), cv::Scalar::all(256));
    ball.T_world_solid.translation() = Eigen::Vector3d(0.03, 0.02, 0.05);
  }
  FrameInputs inputs() const {
    FrameInputs in;
    in.background = &camera;
    in.T_world_camera = board_camera();
    in.liquid = {liquid.positions, liquid.normals, liquid.indices};
    in.solids = {&ball, 1};
    in.tank = Tank{{-0.12f, -0.12f, 0.0f}, {0.12f, 0.12f, 0.08f}};
    in.overlay = "FPS 30.0  SIM 120 HZ\nLATENCY 30.0 MS\nTRACKING OK";
    return in;
  }
};

// CPU time of the whole process (all threads: ours and the Vulkan driver's), ns.
std::int64_t process_cpu_ns() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto ns = [](const timeval& t) { return std::int64_t{t.tv_sec} * 1000000000 + std::int64_t{t.tv_usec} * 1000; };
  return ns(u.ru_utime) + ns(u.ru_stime);
}

// Page faults of the whole process so far: memory the driver takes back from
// the kernel each frame shows here, independent of the machine's load.
std::int64_t process_page_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt + u.ru_majflt;
}

const Load& load() {
  static const Load l;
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
