// Where the GPU surface lays its lattice and its particle grid over the
// particles' box: the CPU's layouts (mesh::ColourFieldBuilder::build and
// sim::NeighbourGrid::build), computed on the host from the box the device
// reduced. Plain C++, so cuda_mesh_twins_test checks them without a GPU.
#pragma once

#include "cuda/mesh/device_lattice.hpp"

namespace arfluid::cuda::mesh {

// Nodes at multiples of `cell` over the box plus a margin of h and one cell,
// in bricks of 8³ (origin, cell, dims, bricks; no arrays). Throws the CPU's
// std::length_error past BrickField::kMaxBricks.
BrickLattice lay_lattice(const Box& box, float cell, float h);

// Cells of h (enlarged by 1.25 until at most NeighbourGrid::kMaxCells) from the box's low corner.
ParticleGrid lay_grid(const Box& box, float h);

}  // namespace arfluid::cuda::mesh
