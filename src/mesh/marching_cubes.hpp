// Marching cubes (Lorensen & Cline 1987) over a sparse BrickField.
//
// The surface is {x : f(x) = iso}; "inside" is f >= iso, and iso must be > 0
// (unstored nodes read 0, i.e. outside), so the result is always closed.
// Only bricks whose value range, together with their +x/+y/+z neighbours',
// straddles iso are visited: cost grows with the surface, not the volume.
//
// The mesh is indexed: each crossed grid edge gets one vertex, owned by the
// edge's lower node, shared by the (up to four) cells around the edge. Vertex
// normals are the negated, normalised field gradient (central differences at
// the nodes, interpolated along the edge), pointing out of the liquid, and
// triangles wind counter-clockwise seen from outside. Two passes over the
// surface bricks (count, then write at prefix-summed offsets) run in parallel
// and give the same mesh, vertex for vertex, for any number of threads.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh/brick_field.hpp"
#include "mesh/mesh.hpp"

namespace arfluid::mesh {

class MarchingCubes {
 public:
  // Overwrites out's geometry (positions, normals, indices, bounds); keeps its
  // stamps. Reuses its buffers and out's between calls.
  void run(const BrickField& field, float iso, Mesh& out);

  // Bricks visited by the last run (the narrow band the surface crosses).
  int surface_brick_count() const noexcept { return static_cast<int>(surface_.size()); }

 private:
  std::vector<Eigen::Vector3i> surface_;   // bricks the surface may cross (may lie at -1 or be unstored)
  std::vector<int32_t> surface_of_brick_;  // per brick of the padded lattice: index into surface_, or -1
  std::vector<int16_t> edge_vertex_;       // per surface brick, node, axis: local vertex number or -1
  std::vector<uint8_t> cube_case_;         // per surface brick and cell: case index
  std::vector<uint32_t> vertex_offset_;    // per surface brick (+1): first vertex
  std::vector<uint32_t> triangle_offset_;  // per surface brick (+1): first triangle
};

}  // namespace arfluid::mesh
