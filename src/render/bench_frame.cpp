// See bench_frame.hpp.
#include "render/bench_frame.hpp"

#include <cmath>
#include <cstdint>

#include "runtime/pose.hpp"

namespace arfluid::render {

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

BenchFrame::BenchFrame()
    : liquid(liquid_block(224, 0.12f, 0.04f)),
      ball(make_solid(sim::SolidType::sphere, 0.03f, Eigen::Vector3f::Zero(), 0.0f, Pose::Identity())) {
  calib.image_width = 1280;
  calib.image_height = 720;
  calib.camera_matrix = cv::Matx33d(1000, 0, 640, 0, 1000, 360, 0, 0, 1);
  calib.distortion = {0, 0, 0, 0, 0};
  camera.create(calib.image_height, calib.image_width, CV_8UC3);
  cv::randu(camera, cv::Scalar::all(0), cv::Scalar::all(256));
  ball.t_world_solid = Eigen::Vector3f(0.03f, 0.02f, 0.05f);
}

FrameInputs BenchFrame::inputs() const {
  FrameInputs in;
  in.background = &camera;
  in.T_world_camera = look_at_camera(Eigen::Vector3d(0.0, -0.32, 0.30), Eigen::Vector3d::Zero());
  in.liquid = {liquid.positions, liquid.normals, liquid.indices};
  in.solids = {&ball, 1};
  in.tank = Tank{{-0.12f, -0.12f, 0.0f}, {0.12f, 0.12f, 0.08f}};
  in.overlay = "FPS 30.0  SIM 120 HZ\nLATENCY 30.0 MS\nTRACKING OK";
  return in;
}

}  // namespace arfluid::render
