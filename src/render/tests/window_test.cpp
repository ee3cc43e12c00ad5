// Window mode under a real X server (ctest runs this under with_xvfb.sh): a GLFW
// window opens, 60 frames are rendered and presented with vsync off, more
// with vsync on and after a resize (the swapchain is rebuilt), and everything
// closes cleanly with the validation layer silent. Without a display this
// test fails rather than skips: window mode must really be exercised.
#include <cstdlib>

#include <gtest/gtest.h>

#include "render/renderer.hpp"
#include "render/tests/render_test_support.hpp"
#include "render/window.hpp"

namespace arfluid::render {
namespace {

FrameInputs scene(const cv::Mat& camera, const TriangleMesh& liquid, std::string_view overlay) {
  FrameInputs in;
  in.background = &camera;
  in.T_world_camera = make_pose(0, 0, -0.5, 1, 0, 0, 0);
  in.liquid = testing::view_of(liquid);
  in.overlay = overlay;
  return in;
}

TEST(WindowMode, OpensRendersSixtyFramesAndClosesCleanly) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "no DISPLAY: run under xvfb-run (ctest does)";
  const auto calib = testing::test_calibration();
  const TriangleMesh liquid = testing::sphere_at({0, 0, 0}, 0.05f, 24, 48);
  cv::Mat camera(calib.image_height, calib.image_width, CV_8UC3);
  cv::randu(camera, cv::Scalar::all(0), cv::Scalar::all(256));
  for (const bool vsync : {false, true}) {
    Window window(calib.image_width, calib.image_height, "arfluid window test");
    RendererConfig cfg = testing::offscreen_config();
    cfg.vsync = vsync;
    Renderer renderer(calib, cfg, &window);
    for (int i = 0; i < 60 && !window.should_close(); ++i) {
      window.poll_events();
      renderer.render(scene(camera, liquid, vsync ? "VSYNC ON" : "VSYNC OFF"));
    }
    renderer.finish();
    EXPECT_EQ(renderer.stats().frames, 60u);
    // What was presented is what was drawn: the offscreen copy of the last frame is the scene.
    cv::Mat last;
    renderer.read_frame(last);
    EXPECT_GT(testing::mean_abs_error(last, cv::Mat::zeros(last.size(), last.type())), 50.0);

    window.set_size(2 * calib.image_width, 2 * calib.image_height);
    for (int i = 0; i < 10; ++i) {
      window.poll_events();
      renderer.render(scene(camera, liquid, "RESIZED"));
    }
    renderer.finish();
    EXPECT_GE(renderer.stats().swapchain_recreations, 1u);
    EXPECT_EQ(renderer.stats().validation_messages, 0u);
  }
}

}  // namespace
}  // namespace arfluid::render
