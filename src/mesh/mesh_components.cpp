// Union-find over shared vertices (see mesh_components.hpp).
#include "mesh/mesh_components.hpp"

#include <limits>
#include <numeric>

namespace arfluid::mesh {

uint32_t MeshComponents::find(uint32_t v) noexcept {
  while (parent_[v] != v) {
    parent_[v] = parent_[parent_[v]];  // path halving
    v = parent_[v];
  }
  return v;
}

size_t MeshComponents::label(const Mesh& m) {
  const size_t n = m.positions.size();
  parent_.resize(n);
  std::iota(parent_.begin(), parent_.end(), 0u);
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const uint32_t a = find(m.indices[t]);
    for (int e = 1; e < 3; ++e) {
      const uint32_t b = find(m.indices[t + e]);
      if (a != b) parent_[b] = a;
    }
  }
  constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  remap_.assign(n, kNone);
  component_.resize(n);
  uint32_t count = 0;
  for (size_t v = 0; v < n; ++v) {
    const uint32_t r = find(static_cast<uint32_t>(v));
    if (remap_[r] == kNone) remap_[r] = count++;
    component_[v] = remap_[r];
  }
  return count;
}

void MeshComponents::remove_small(Mesh& m, size_t min_triangles) {
  if (min_triangles == 0 || m.indices.empty()) return;
  const size_t count = label(m);
  triangles_of_.assign(count, 0);
  for (size_t t = 0; t < m.indices.size(); t += 3) ++triangles_of_[component_[m.indices[t]]];

  constexpr uint32_t kDropped = std::numeric_limits<uint32_t>::max();
  remap_.assign(m.positions.size(), kDropped);
  uint32_t kept = 0;
  for (size_t v = 0; v < m.positions.size(); ++v) {
    if (triangles_of_[component_[v]] < min_triangles) continue;
    remap_[v] = kept;
    m.positions[kept] = m.positions[v];
    m.normals[kept] = m.normals[v];
    ++kept;
  }
  m.positions.resize(kept);
  m.normals.resize(kept);
  size_t out = 0;
  for (size_t t = 0; t < m.indices.size(); t += 3) {
    if (remap_[m.indices[t]] == kDropped) continue;
    for (int e = 0; e < 3; ++e) m.indices[out + e] = remap_[m.indices[t + e]];
    out += 3;
  }
  m.indices.resize(out);
  update_bounds(m);
}

}  // namespace arfluid::mesh
