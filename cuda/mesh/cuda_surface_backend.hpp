// The CUDA surface backend (src/mesh/surface_backend.hpp): CudaSurfaceMesher
// behind the --backend seam. A simulation on the CUDA solver backend is meshed
// from its device positions (CudaBackend::device_positions, valid once its
// step has been waited for, which Simulation::step does); any other from the
// host positions, uploaded.
#pragma once

#include <memory>

#include "mesh/surface_backend.hpp"

namespace arfluid::cuda::mesh {

// Throws CudaError when there is no usable device.
std::unique_ptr<arfluid::mesh::SurfaceBackend> make_cuda_surface_backend(const arfluid::mesh::SurfaceParams& params);

}  // namespace arfluid::cuda::mesh
