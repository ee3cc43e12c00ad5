// Host call of the GPU's row gather (see colour_twin.hpp).
#include "cuda/mesh/tests/colour_twin.hpp"

#include "cuda/mesh/colour_row.cuh"

namespace arfluid::cuda::mesh::twins {

void colour_row(const ParticleGrid& g, float h, float scale, const BrickLattice& f, int brick, int j, int k,
                float out[kBrick]) {
  gather_row(g, h, scale, f, brick, j, k, out);
}

}  // namespace arfluid::cuda::mesh::twins
