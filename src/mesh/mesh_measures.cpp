// Mesh area, volume and edge topology (see mesh_measures.hpp).
#include "mesh/mesh_measures.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace arfluid::mesh {

double surface_area(const Mesh& m) {
  double area = 0;
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const Eigen::Vector3d a = m.positions[m.indices[t]].cast<double>();
    const Eigen::Vector3d b = m.positions[m.indices[t + 1]].cast<double>();
    const Eigen::Vector3d c = m.positions[m.indices[t + 2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

double enclosed_volume(const Mesh& m) {
  // Relative to a vertex, so large world offsets cost no precision.
  const Eigen::Vector3d o = m.positions.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(m.positions[0].cast<double>());
  double six_v = 0;
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const Eigen::Vector3d a = m.positions[m.indices[t]].cast<double>() - o;
    const Eigen::Vector3d b = m.positions[m.indices[t + 1]].cast<double>() - o;
    const Eigen::Vector3d c = m.positions[m.indices[t + 2]].cast<double>() - o;
    six_v += a.dot(b.cross(c));
  }
  return six_v / 6.0;
}

EdgeReport check_edges(const Mesh& m) {
  // Each directed edge as (min, max, direction); sorting groups an undirected edge's uses.
  struct Use {
    uint32_t lo, hi;
    bool forward;
    bool operator<(const Use& o) const { return lo != o.lo ? lo < o.lo : hi < o.hi; }
  };
  std::vector<Use> uses;
  uses.reserve(m.indices.size());
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = m.indices[t + e], b = m.indices[t + (e + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), a < b});
    }
  }
  std::sort(uses.begin(), uses.end());
  EdgeReport r;
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    int forward = 0;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) forward += uses[j++].forward;
    const size_t count = j - i;
    ++r.edges;
    if (count == 1) ++r.boundary_edges;
    if (count > 2) ++r.non_manifold_edges;
    if (count == 2 && forward != 1) ++r.misoriented_edges;
    i = j;
  }
  return r;
}

}  // namespace arfluid::mesh
