// PLY files of the liquid surface (Turk 1994's format, as MeshLab and Blender read it).
//
// write_ply writes binary_little_endian 1.0: `element vertex` with float
// x y z nx ny nz, `element face` with `list uchar uint vertex_indices`, and a
// comment carrying the mesh's frame id and time, through write_file_atomically
// (runtime/atomic_file.hpp): a reader never sees half a mesh, a failed write
// leaves any earlier file intact, and only a regular file is ever replaced.
//
// read_ply reads ascii, binary_little_endian and binary_big_endian files with
// any scalar types, extra properties and extra elements; polygons are fanned
// into triangles; missing normals are recomputed from the faces.
#pragma once

#include <string>

#include "mesh/mesh.hpp"

namespace arfluid::mesh {

// Throws InputError(path, ...) when the file cannot be written.
void write_ply(const std::string& path, const Mesh& mesh);

// Throws InputError(path, fault) for a missing, truncated or malformed file.
Mesh read_ply(const std::string& path);

}  // namespace arfluid::mesh
