// The liquid's surface as the renderer consumes it: an indexed triangle mesh.
//
// Built by SurfaceMesher (surface_mesher.hpp) after each simulation step and
// handed to the renderer through a newest-wins mailbox. Vertices are shared
// between the triangles that meet at them (marching cubes puts one vertex on
// each grid edge the surface crosses), so `indices` describes a connected,
// closed surface, not a triangle soup. The arrays are MeshArrays
// (mesh_memory.hpp): std::vectors whose memory a backend may pin, so the CUDA
// mesher downloads straight into them; resize() leaves new elements unset.
#pragma once

#include <cstddef>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mesh/mesh_memory.hpp"
#include "runtime/time.hpp"

namespace arfluid::mesh {

struct Mesh {
  MeshArray<Eigen::Vector3f> positions;  // world coordinates, metres
  MeshArray<Eigen::Vector3f> normals;    // unit, outward, per vertex
  MeshArray<uint32_t> indices;           // triangles, counter-clockwise seen from outside
  Eigen::AlignedBox3f bounds;            // of positions (empty box when no vertices)
  FrameId frame_id = kNoFrame;           // input frame / sim step it was built from
  int64_t t_ns = 0;                      // time the surface describes
  size_t triangle_count() const { return indices.size() / 3; }
};

// Empties the geometry but keeps the buffers' capacity (and the stamps).
inline void clear_geometry(Mesh& m) noexcept {
  m.positions.clear();
  m.normals.clear();
  m.indices.clear();
  m.bounds.setEmpty();
}

// Sets `bounds` from `positions`.
inline void update_bounds(Mesh& m) noexcept {
  m.bounds.setEmpty();
  for (const Eigen::Vector3f& p : m.positions) m.bounds.extend(p);
}

}  // namespace arfluid::mesh
