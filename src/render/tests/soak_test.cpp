// 1 000 frames with a liquid mesh whose size changes every frame: the liquid
// buffers stop growing once they hold the largest mesh, resident memory does
// not keep growing, and the validation layer stays silent throughout. And on a CPU
// device, the driver's per-frame memory is reused, not faulted back in from
// the kernel every frame (cpu_device_heap.hpp).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "render/bench_frame.hpp"
#include "render/cpu_device_heap.hpp"
#include "render/renderer.hpp"
#include "render/tests/render_test_support.hpp"
#include "runtime/machine.hpp"

namespace arfluid::render {
namespace {

// Resident set size in bytes, from /proc/self/statm (second field, pages).
long resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

TEST(RendererSoak, CpuDeviceReusesDriverMemoryBetweenFrames) {
  EXPECT_TRUE(keep_freed_memory_in_heap());  // glibc takes all three settings
  const BenchFrame load;  // 1280x720, a 200 700-triangle liquid: ~36 MB of lavapipe binning memory a frame
  RendererConfig cfg = testing::offscreen_config();
  cfg.read_back = false;
  Renderer renderer(load.calib, cfg);
  ASSERT_EQ(renderer.context().properties().deviceType, VK_PHYSICAL_DEVICE_TYPE_CPU)
      << renderer.context().properties().deviceName << " is not lavapipe: ctest points the Vulkan loader at "
      << "lavapipe's ICD (mesa-vulkan-drivers)";
  const FrameInputs in = load.inputs();
  for (int i = 0; i < 5; ++i) renderer.render(in);
  renderer.finish();
  constexpr int kFrames = 10;
  const std::int64_t before = process_page_faults();
  for (int i = 0; i < kFrames; ++i) {
    renderer.render(in);
    renderer.finish();
  }
  // glibc's defaults return that memory to the kernel after each frame: ~7 000
  // faults per frame here. Kept in the heap, a frame faults at most a few hundred.
  const double per_frame = static_cast<double>(process_page_faults() - before) / kFrames;
  EXPECT_LT(per_frame, 1000.0);
  EXPECT_EQ(renderer.stats().validation_messages, 0u);
}

TEST(RendererSoak, ThousandFramesOfChangingMeshAllocateNothing) {
  const auto calib = testing::test_calibration();
  Renderer renderer(calib, testing::offscreen_config());
  // Meshes from ~1 000 to ~20 000 triangles; frame i uses a different one each time.
  std::vector<TriangleMesh> meshes;
  for (int k = 0; k < 13; ++k) meshes.push_back(testing::sphere_at({0, 0, 0}, 0.04f + 0.004f * k, 16 + 4 * k, 32 + 8 * k));
  cv::Mat camera(calib.image_height, calib.image_width, CV_8UC3);
  cv::randu(camera, cv::Scalar::all(0), cv::Scalar::all(256));
  Solid ball = make_solid(sim::SolidType::sphere, 0.03f, Eigen::Vector3f::Zero(), 0.0f, Pose::Identity());
  const Tank tank{{-0.15f, -0.15f, -0.1f}, {0.15f, 0.15f, 0.1f}};
  const Pose marker = Pose::Identity();
  char overlay[64];

  FrameInputs in;
  in.background = &camera;
  in.solids = {&ball, 1};
  in.tank = tank;
  in.axes = {&marker, 1};
  in.T_world_camera = make_pose(0, -0.3, 0.35, 0.35, 0.94, 0.0, 0.0);
  auto frame = [&](int i) {
    const TriangleMesh& m = meshes[(i * 7) % meshes.size()];
    // Each frame also drops a different number of triangles, so no two frames match.
    const std::size_t triangles = m.indices.size() / 3 - static_cast<std::size_t>(i % 97);
    in.liquid = {m.positions, m.normals, std::span<const std::uint32_t>(m.indices.data(), 3 * triangles)};
    ball.t_world_solid = Eigen::Vector3f(0.05f * std::sin(i * 0.05f), 0.0f, 0.02f);  // moves, same shape
    std::snprintf(overlay, sizeof(overlay), "FRAME %d\nTRIANGLES %zu", i, triangles);
    in.overlay = overlay;
    renderer.render(in);
  };

  constexpr int kWarmup = 50, kFrames = 1000;
  for (int i = 0; i < kWarmup; ++i) frame(i);
  renderer.finish();
  const RendererStats warm = renderer.stats();
  // Resident memory every 100 frames. A leak grows it in nearly every
  // interval (one page per 100 frames is 41 bytes a frame); the heap reaching
  // a new high-water mark grows it in one step of about 1 MB, once or twice
  // per run, at frames that differ between machines.
  constexpr int kInterval = 100;
  const long rss_warm = resident_bytes();
  long rss_done = rss_warm;
  int intervals_grown = 0;
  for (int i = kWarmup; i < kWarmup + kFrames; ++i) {
    frame(i);
    if ((i - kWarmup + 1) % kInterval == 0) {
      renderer.finish();
      const long rss = resident_bytes();
      intervals_grown += rss > rss_done;
      rss_done = rss;
    }
  }
  const RendererStats done = renderer.stats();

  EXPECT_EQ(done.frames, static_cast<std::uint64_t>(kWarmup + kFrames));
  EXPECT_EQ(done.liquid_buffer_bytes, warm.liquid_buffer_bytes);
  EXPECT_EQ(done.liquid_reallocations, warm.liquid_reallocations);
  EXPECT_EQ(done.geometry_rebuilds, warm.geometry_rebuilds);
  // Geometric growth: each of the 6 buffers (3 per slot) reallocates at most
  // once for its first mesh and then once per doubling up to the largest.
  const auto doublings = [](double largest, double first) { return std::ceil(std::log2(largest / first)); };
  const TriangleMesh &first = meshes[0], &largest = meshes.back();
  const double bound = 2 * (2 * (1 + doublings(largest.positions.size(), first.positions.size())) +
                            (1 + doublings(largest.indices.size(), first.indices.size())));
  EXPECT_LE(static_cast<double>(warm.liquid_reallocations), bound);
  EXPECT_LE(intervals_grown, 3) << "RSS grew in " << intervals_grown << " of " << kFrames / kInterval
                                << " intervals of " << kInterval << " frames: a leak";
  EXPECT_LT(rss_done - rss_warm, 4L << 20) << "RSS grew from " << rss_warm << " to " << rss_done << " bytes";
  EXPECT_EQ(done.validation_messages, 0u);
}

}  // namespace
}  // namespace arfluid::render
