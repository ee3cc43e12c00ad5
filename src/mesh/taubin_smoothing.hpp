// Taubin lambda/mu smoothing (Taubin 1995, "A signal processing approach to
// fair surface design"): a shrinking Laplacian step (lambda > 0) followed by an
// inflating one (mu < -lambda), so the surface loses grid ripples without the
// volume loss of plain Laplacian smoothing. Uniform (umbrella) weights over
// each vertex's edge neighbours. Normals are recomputed afterwards as
// area-weighted face normals, outward since the winding is.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/mesh.hpp"

namespace arfluid::mesh {

class TaubinSmoothing {
 public:
  // `steps` lambda/mu pairs; then normals and bounds are recomputed.
  void run(Mesh& m, int steps, float lambda, float mu);

 private:
  void build_adjacency(const Mesh& m);
  void laplacian_step(MeshArray<Eigen::Vector3f>& p, float factor);

  std::vector<uint32_t> start_;      // CSR: neighbours of v are neighbour_[start_[v]..start_[v+1])
  std::vector<uint32_t> neighbour_;
  std::vector<uint64_t> edges_;      // scratch: directed edges (a << 32 | b)
  // Swapped with the positions each step, so the positions end each lambda/mu
  // pair in their own block (pinned, when the CUDA mesher made it).
  MeshArray<Eigen::Vector3f> next_;
};

// Area-weighted vertex normals from the triangles (outward for CCW winding).
void recompute_normals(Mesh& m);

}  // namespace arfluid::mesh
