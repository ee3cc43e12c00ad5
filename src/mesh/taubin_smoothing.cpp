// Taubin lambda/mu smoothing (see taubin_smoothing.hpp).
#include "mesh/taubin_smoothing.hpp"

#include <algorithm>

namespace arfluid::mesh {

void TaubinSmoothing::build_adjacency(const Mesh& m) {
  const size_t n = m.positions.size();
  edges_.clear();
  edges_.reserve(m.indices.size() * 2);
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    for (int e = 0; e < 3; ++e) {
      const uint64_t a = m.indices[t + e], b = m.indices[t + (e + 1) % 3];
      edges_.push_back(a << 32 | b);
      edges_.push_back(b << 32 | a);
    }
  }
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
  start_.assign(n + 1, 0);
  neighbour_.resize(edges_.size());
  for (size_t i = 0; i < edges_.size(); ++i) {
    ++start_[(edges_[i] >> 32) + 1];
    neighbour_[i] = static_cast<uint32_t>(edges_[i] & 0xffffffffu);
  }
  for (size_t v = 0; v < n; ++v) start_[v + 1] += start_[v];
}

void TaubinSmoothing::laplacian_step(MeshArray<Eigen::Vector3f>& p, float factor) {
  const int n = static_cast<int>(p.size());
  next_.resize(p.size());
#pragma omp parallel for schedule(static)
  for (int v = 0; v < n; ++v) {
    const uint32_t b = start_[v], e = start_[v + 1];
    if (b == e) {
      next_[v] = p[v];
      continue;
    }
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    for (uint32_t i = b; i < e; ++i) mean += p[neighbour_[i]];
    mean /= static_cast<float>(e - b);
    next_[v] = p[v] + factor * (mean - p[v]);
  }
  p.swap(next_);
}

void TaubinSmoothing::run(Mesh& m, int steps, float lambda, float mu) {
  if (steps <= 0 || m.indices.empty()) return;
  build_adjacency(m);
  for (int s = 0; s < steps; ++s) {
    laplacian_step(m.positions, lambda);
    laplacian_step(m.positions, mu);
  }
  recompute_normals(m);
  update_bounds(m);
}

void recompute_normals(Mesh& m) {
  m.normals.assign(m.positions.size(), Eigen::Vector3f::Zero());
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const uint32_t a = m.indices[t], b = m.indices[t + 1], c = m.indices[t + 2];
    // The cross product's length is twice the area: the weighting comes free.
    const Eigen::Vector3f n = (m.positions[b] - m.positions[a]).cross(m.positions[c] - m.positions[a]);
    m.normals[a] += n;
    m.normals[b] += n;
    m.normals[c] += n;
  }
  for (Eigen::Vector3f& n : m.normals) {
    const float len = n.norm();
    n = len > 0.0f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
  }
}

}  // namespace arfluid::mesh
