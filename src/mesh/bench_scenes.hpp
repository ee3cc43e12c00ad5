// The liquids the mesh benchmarks time (`arfluid bench mesh`, mesh_bench), all
// particles on a 1 cm lattice as a scene's blocks are laid out:
//   block_10k   22^3 particles, a full cube: most of its box is liquid;
//   ball_10k    a lattice ball of ~10k particles;
//   sheet_10k   a two-spacing-thick slab across the diagonal of a 61 cm cube:
//               about the block's particle count in a box of 14x its lattice
//               nodes, with 3-4x its surface;
//   block_100k  46^3 particles.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace arfluid::mesh {

enum class BenchSceneKind { block_10k, ball_10k, sheet_10k, block_100k };
inline constexpr int kBenchSceneCount = 4;

struct BenchScene {
  std::string name;
  float spacing = 0;
  std::vector<Eigen::Vector3f> positions;
};

BenchScene make_bench_scene(BenchSceneKind kind);

}  // namespace arfluid::mesh
