// Benchmark liquids (see bench_scenes.hpp).
#include "mesh/bench_scenes.hpp"

#include <cmath>

#include "mesh/lattice_shapes.hpp"

namespace arfluid::mesh {

BenchScene make_bench_scene(BenchSceneKind kind) {
  constexpr float s = 0.01f;
  const auto all = [](const Eigen::Vector3f&) { return true; };
  BenchScene scene;
  scene.spacing = s;
  switch (kind) {
    case BenchSceneKind::block_10k:
      scene.name = "block_10k";
      scene.positions = lattice_fill(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(21 * s), s, all);
      break;
    case BenchSceneKind::ball_10k:
      scene.name = "ball_10k";
      scene.positions = lattice_ball(Eigen::Vector3f::Zero(), 13.4f * s, s);
      break;
    case BenchSceneKind::sheet_10k: {
      scene.name = "sheet_10k";
      const float side = 61 * s;
      const Eigen::Vector3f n = Eigen::Vector3f::Ones().normalized();
      const Eigen::Vector3f c = Eigen::Vector3f::Constant(side / 2);
      scene.positions = lattice_fill(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(side), s,
                                     [&](const Eigen::Vector3f& p) { return std::abs(n.dot(p - c)) <= 1.05f * s; });
      break;
    }
    case BenchSceneKind::block_100k:
      scene.name = "block_100k";
      scene.positions = lattice_fill(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(45 * s), s, all);
      break;
  }
  return scene;
}

}  // namespace arfluid::mesh
