// What the GPU surface's kernels share (plain structs, host and device): the
// particle grid the colour field gathers from, the sparse brick lattice it is
// stored on, and the bricks marching cubes visits. Each mirrors a CPU type of
// src/mesh and src/sim array for array:
//   ParticleGrid   sim::NeighbourGrid (cells of h over the particles' box, stable by index)
//   BrickLattice   mesh::BrickField (8³-node bricks, slot per brick or -1, values x fastest)
//   SurfaceBricks  mesh::MarchingCubes' surface bricks, edge numbering and offsets
#pragma once

#include <cstdint>

#include <vector_types.h>

namespace arfluid::cuda::mesh {

constexpr int kBrick = 8;                             // nodes per brick edge (BrickField::kBrick)
constexpr int kBrickNodes = kBrick * kBrick * kBrick;  // 512
constexpr int kEdgesPerBrick = 3 * kBrickNodes;        // one x, y and z edge per node

// The particles' box over their finite positions.
struct Box {
  float lo[3], hi[3];
  uint32_t finite;  // particles with three finite coordinates
};

struct ParticleGrid {
  float origin[3] = {0, 0, 0};
  float inv_cell = 0;
  int dims[3] = {1, 1, 1};
  int cells = 1;
  const uint32_t* cell_start = nullptr;  // cells + 1 entries (non-finite particles sort past the last)
  const float4* sorted = nullptr;        // positions in cell order
};

struct BrickLattice {
  float origin[3] = {0, 0, 0};  // node (0,0,0)
  float cell = 0;               // node spacing
  int dims[3] = {0, 0, 0};      // bricks per axis
  int bricks = 0;
  int active = 0;                        // stored bricks (slots)
  const int32_t* slot_of_brick = nullptr;  // per brick: slot or -1
  const int32_t* active_brick = nullptr;   // per slot: linear brick index, increasing
  const float* values = nullptr;           // per slot: kBrickNodes values
  const float* range = nullptr;            // per slot: min, max
};

// The candidate bricks of marching cubes on the lattice padded by one brick at
// the low faces (bricks -1 .. dims-1 per axis), in linear padded order.
struct SurfaceBricks {
  int count = 0;
  const int32_t* surface_of_padded = nullptr;  // per padded brick: index into the surface bricks or -1
  const int32_t* padded_brick = nullptr;       // per surface brick: its padded linear index
  const int16_t* edge_vertex = nullptr;        // per surface brick, node, axis: vertex number in the brick or -1
  const uint8_t* cube_case = nullptr;          // per surface brick and cell
  const uint2* offset = nullptr;               // count + 1: first vertex (x) and triangle (y) of each brick, then the totals
};

}  // namespace arfluid::cuda::mesh
