// Marching cubes on the GPU with stream compaction: the twin of
// src/mesh/marching_cubes.cpp, giving the same indexed mesh (vertex for vertex,
// triangle for triangle, in the same order) from the same brick lattice.
//
//   find_surface_bricks  per padded brick: does the value range of it and its
//                        +x/+y/+z neighbours straddle iso; CUB scan, compacted list
//   number_edges         pass 1, one block per surface brick, one thread per node:
//                        crossed edges numbered by a block scan in node order, cell
//                        cases, then one CUB scan of the bricks' vertex and triangle counts
//   write_mesh           pass 2: vertices (interpolated position, gradient normal)
//                        and triangles at the scanned offsets, shared vertices looked
//                        up in the owning brick's numbering; the vertices' box
// All enqueue on `stream`; the host reads the counts between them to size buffers.
#pragma once

#include <cstddef>
#include <cstdint>

#include <cuda_runtime_api.h>

#include "cuda/mesh/device_lattice.hpp"

namespace arfluid::cuda::mesh {

// The case and triangle tables (src/mesh/marching_cubes_tables.cpp) into constant memory.
void upload_marching_cubes_tables();

// Padded bricks of a lattice: (dims + 1) per axis.
long long padded_bricks(const BrickLattice& lattice);

// flags, scan: one int per padded brick. Writes surface_of_padded, padded_brick and *count.
void find_surface_bricks(const BrickLattice& lattice, float iso, int32_t* flags, int32_t* scan, void* temp,
                         size_t temp_bytes, int32_t* surface_of_padded, int32_t* padded_brick, int32_t* count,
                         cudaStream_t stream);

// Pass 1 over surface.count bricks. counts: count + 1 entries of scratch (each
// brick's vertices and triangles); offset (count + 1) receives their exclusive
// scan, one scan of both, the totals at [count]. temp: CUB scratch for it.
void number_edges(const BrickLattice& lattice, float iso, const SurfaceBricks& surface, int16_t* edge_vertex,
                  uint8_t* cube_case, uint2* counts, uint2* offset, void* temp, size_t temp_bytes, cudaStream_t stream);
size_t offset_scan_temp_bytes(int n);

// What pass 2 leaves for the host besides the mesh, read back in one copy.
// The vertices' box as order-preserving integer keys of the floats, combined
// with integer atomicMax: min and max are exact, so the box is the same bits
// whatever order the blocks run in, and the one update_bounds gives of the same
// vertices (up to the sign of a zero, which == does not see).
struct MeshTail {
  uint32_t lo_inverted[3];  // ~key(min): all fields start at 0 and only grow
  uint32_t hi[3];           // key(max)
  int32_t fault;            // non-zero: an edge a triangle used had no vertex (never, for a consistent lattice)
};

// Pass 2. positions and normals: 3 floats a vertex; indices: 3 a triangle; *tail zeroed, then filled.
void write_mesh(const BrickLattice& lattice, float iso, const SurfaceBricks& surface, float* positions, float* normals,
                uint32_t* indices, MeshTail* tail, cudaStream_t stream);

// The box in a tail (meaningful when the mesh has vertices).
void tail_bounds(const MeshTail& tail, float lo[3], float hi[3]);

}  // namespace arfluid::cuda::mesh
