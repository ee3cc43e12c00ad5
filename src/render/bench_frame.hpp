// The renderer's benchmark frame, the load: a 1280x720 camera image
// (random, uploaded every frame), a closed liquid mesh of ~200 000 triangles
// (a wavy block filling the tank, as the mesh stage delivers a tank of
// liquid), one solid sphere, the tank (translucent walls and edges) and a
// three-line overlay, seen from above the board at an angle. Shared by
// render_bench (Google Benchmark) and `arfluid bench render`, so both time the
// same frame.
#pragma once

#include <opencv2/core.hpp>

#include "capture/calibration.hpp"
#include "render/scene.hpp"
#include "render/shapes.hpp"

namespace arfluid::render {

// A closed surface, CCW outward: a wavy top of (n x n) vertices, a flat bottom
// on the tank floor of the same resolution, and four side walls;
// 4 (n-1)^2 + 8 (n-1) triangles (n = 224 gives 200 700).
TriangleMesh liquid_block(int n, float half, float depth);

struct BenchFrame {
  BenchFrame();
  FrameInputs inputs() const;  // views into this object: keep it alive while they are used

  capture::CameraCalibration calib;  // 1280x720, f = 1000 px, no distortion
  TriangleMesh liquid;               // liquid_block(224, 0.12, 0.04): 200 700 triangles
  cv::Mat camera;                    // CV_8UC3, uniform random
  Solid ball;
};

}  // namespace arfluid::render
