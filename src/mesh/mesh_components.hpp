// Connected components of a mesh (triangles joined through shared vertices),
// and the removal of isolated specks: droplets too small to be worth drawing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/mesh.hpp"

namespace arfluid::mesh {

class MeshComponents {
 public:
  // Labels every vertex with its component (0..count-1, in order of first
  // vertex) and returns the number of components.
  size_t label(const Mesh& m);
  const std::vector<uint32_t>& vertex_component() const noexcept { return component_; }

  // Drops every component with fewer than min_triangles triangles, compacting
  // the vertex arrays (order kept) and recomputing bounds.
  void remove_small(Mesh& m, size_t min_triangles);

 private:
  uint32_t find(uint32_t v) noexcept;
  std::vector<uint32_t> parent_;
  std::vector<uint32_t> component_;
  std::vector<uint32_t> triangles_of_;
  std::vector<uint32_t> remap_;
};

}  // namespace arfluid::mesh
