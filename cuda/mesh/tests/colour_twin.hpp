// The GPU's row gather (colour_row.cuh) called on the host, so a test can hold
// it against the CPU's colour field without a GPU.
#pragma once

#include "cuda/mesh/device_lattice.hpp"

namespace arfluid::cuda::mesh::twins {

void colour_row(const ParticleGrid& g, float h, float scale, const BrickLattice& f, int brick, int j, int k,
                float out[kBrick]);

}  // namespace arfluid::cuda::mesh::twins
