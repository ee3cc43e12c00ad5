// What can be measured on a triangle mesh: area, enclosed volume, and whether
// it is a closed edge-manifold (every edge in exactly two triangles, used once
// in each direction, as a consistently wound closed surface must be).
#pragma once

#include <cstddef>

#include "mesh/mesh.hpp"

namespace arfluid::mesh {

double surface_area(const Mesh& m);

// Signed volume by the divergence theorem: positive when the surface is closed
// and wound counter-clockwise seen from outside.
double enclosed_volume(const Mesh& m);

struct EdgeReport {
  size_t edges = 0;              // distinct undirected edges
  size_t boundary_edges = 0;     // in one triangle only (a hole)
  size_t non_manifold_edges = 0; // in three or more triangles
  size_t misoriented_edges = 0;  // in two triangles that run it the same way
  bool closed_manifold() const { return edges > 0 && boundary_edges == 0 && non_manifold_edges == 0 && misoriented_edges == 0; }
};
EdgeReport check_edges(const Mesh& m);

}  // namespace arfluid::mesh
