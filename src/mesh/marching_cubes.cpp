// Sparse, parallel marching cubes with shared edge vertices (see marching_cubes.hpp).
#include "mesh/marching_cubes.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <stdexcept>

#include "mesh/marching_cubes_tables.hpp"

namespace arfluid::mesh {

namespace {

constexpr int kA = kB + 3;  // apron: nodes -1..kB+1 of a brick along each axis
constexpr int kApronNodes = kA * kA * kA;
constexpr int kEdgesPerBrick = BrickField::kBrickNodes * 3;

constexpr int apron_index(int i, int j, int k) noexcept { return (i + 1) + kA * ((j + 1) + kA * (k + 1)); }
constexpr int apron_step[3] = {1, kA, kA * kA};

// Copies nodes -1..9 (per axis) around brick b into `apron`; unstored nodes read 0.
void gather_apron(const BrickField& field, const Eigen::Vector3i& b, float* apron) noexcept {
  struct Segment {
    int first, count, brick_offset, local_first;
  };
  static constexpr Segment kSegments[3] = {{-1, 1, -1, kB - 1}, {0, kB, 0, 0}, {kB, 2, 1, 0}};
  for (const Segment& sz : kSegments) {
    for (const Segment& sy : kSegments) {
      for (const Segment& sx : kSegments) {
        const int slot = field.slot_of(b + Eigen::Vector3i(sx.brick_offset, sy.brick_offset, sz.brick_offset));
        const float* src = slot >= 0 ? field.values(slot) : nullptr;
        for (int k = 0; k < sz.count; ++k) {
          for (int j = 0; j < sy.count; ++j) {
            float* dst = apron + apron_index(sx.first, sy.first + j, sz.first + k);
            if (!src) {
              std::fill(dst, dst + sx.count, 0.0f);
              continue;
            }
            const float* row = src + BrickField::local_index(sx.local_first, sy.local_first + j, sz.local_first + k);
            for (int i = 0; i < sx.count; ++i) dst[i] = row[i];  // short rows: a loop beats memmove
          }
        }
      }
    }
  }
}

// Central-difference gradient (in units of 1/cell) at apron node a.
inline Eigen::Vector3f gradient(const float* apron, int a) noexcept {
  return 0.5f * Eigen::Vector3f(apron[a + apron_step[0]] - apron[a - apron_step[0]],
                                apron[a + apron_step[1]] - apron[a - apron_step[1]],
                                apron[a + apron_step[2]] - apron[a - apron_step[2]]);
}

// The case index of the cell whose corner 0 is apron node a: bit c set when
// corner c is outside (corners numbered as in the tables).
inline uint8_t cube_case(const uint8_t* outside, int a) noexcept {
  constexpr int x = 1, y = kA, z = kA * kA;
  return static_cast<uint8_t>(outside[a] | outside[a + x] << 1 | outside[a + x + y] << 2 | outside[a + y] << 3 |
                              outside[a + z] << 4 | outside[a + x + z] << 5 | outside[a + x + y + z] << 6 |
                              outside[a + y + z] << 7);
}

}  // namespace

void MarchingCubes::run(const BrickField& field, float iso, Mesh& out) {
  if (!(iso > 0.0f)) throw std::invalid_argument("MarchingCubes: iso-level must be > 0 (unstored nodes read 0)");
  clear_geometry(out);
  surface_.clear();

  // Candidates: every brick that owns a cell or edge touching a stored brick,
  // i.e. each stored brick and its -x/-y/-z neighbours (bricks at -1 included,
  // so a surface touching the lattice's low faces still closes).
  const Eigen::Vector3i dims = field.brick_dims();
  const Eigen::Vector3i padded = dims + Eigen::Vector3i::Ones();
  auto padded_index = [&](const Eigen::Vector3i& b) {
    return (b.x() + 1) + padded.x() * ((b.y() + 1) + padded.y() * (b.z() + 1));
  };
  surface_of_brick_.assign(static_cast<size_t>(padded.prod()), -1);
  for (int s = 0; s < field.active_count(); ++s) {
    const Eigen::Vector3i& b = field.brick_of_slot(s);
    for (int dz = -1; dz <= 0; ++dz)
      for (int dy = -1; dy <= 0; ++dy)
        for (int dx = -1; dx <= 0; ++dx) surface_of_brick_[padded_index(b + Eigen::Vector3i(dx, dy, dz))] = 0;
  }
  // Keep the candidates whose cells can straddle iso: the value range of the
  // brick and its + neighbours (an unstored one contributes 0).
  for (int k = -1; k < dims.z(); ++k) {
    for (int j = -1; j < dims.y(); ++j) {
      for (int i = -1; i < dims.x(); ++i) {
        const Eigen::Vector3i b(i, j, k);
        int32_t& mark = surface_of_brick_[padded_index(b)];
        if (mark < 0) continue;
        float lo = iso, hi = -1.0f;
        for (int c = 0; c < 8; ++c) {
          const auto& o = mc::kCornerOffset[c];
          const int slot = field.slot_of(b + Eigen::Vector3i(o[0], o[1], o[2]));
          lo = std::min(lo, slot >= 0 ? field.min_value(slot) : 0.0f);
          hi = std::max(hi, slot >= 0 ? field.max_value(slot) : 0.0f);
        }
        if (lo < iso && hi >= iso) {
          mark = static_cast<int32_t>(surface_.size());
          surface_.push_back(b);
        } else {
          mark = -1;
        }
      }
    }
  }

  const int n = static_cast<int>(surface_.size());
  edge_vertex_.resize(static_cast<size_t>(n) * kEdgesPerBrick);
  cube_case_.resize(static_cast<size_t>(n) * BrickField::kBrickNodes);
  vertex_offset_.assign(static_cast<size_t>(n) + 1, 0);
  triangle_offset_.assign(static_cast<size_t>(n) + 1, 0);

  // Pass 1: number the crossed edges each brick owns; classify its cells.
#pragma omp parallel
  {
    std::array<float, kApronNodes> apron;
    std::array<uint8_t, kApronNodes> outside;
#pragma omp for schedule(dynamic, 2)
    for (int s = 0; s < n; ++s) {
      gather_apron(field, surface_[s], apron.data());
      for (int a = 0; a < kApronNodes; ++a) outside[a] = apron[a] < iso;
      int16_t* ids = edge_vertex_.data() + static_cast<size_t>(s) * kEdgesPerBrick;
      uint8_t* cases = cube_case_.data() + static_cast<size_t>(s) * BrickField::kBrickNodes;
      int vertices = 0;
      uint32_t triangles = 0;
      for (int k = 0; k < kB; ++k) {
        for (int j = 0; j < kB; ++j) {
          for (int i = 0; i < kB; ++i) {
            const int a = apron_index(i, j, k);
            const int l = BrickField::local_index(i, j, k);
            for (int axis = 0; axis < 3; ++axis) {
              ids[3 * l + axis] = outside[a] != outside[a + apron_step[axis]] ? static_cast<int16_t>(vertices++) : int16_t{-1};
            }
            cases[l] = cube_case(outside.data(), a);
            triangles += mc::kTriangleCount[cases[l]];
          }
        }
      }
      vertex_offset_[s + 1] = static_cast<uint32_t>(vertices);
      triangle_offset_[s + 1] = triangles;
    }
  }
  for (int s = 0; s < n; ++s) {
    vertex_offset_[s + 1] += vertex_offset_[s];
    triangle_offset_[s + 1] += triangle_offset_[s];
  }
  out.positions.resize(vertex_offset_[n]);
  out.normals.resize(vertex_offset_[n]);
  out.indices.resize(static_cast<size_t>(triangle_offset_[n]) * 3);

  // Global vertex of the edge (node, axis) where node is brick-local in [0, kB] per axis.
  auto vertex_of = [&](int s, int i, int j, int k, int axis) -> uint32_t {
    if (i < kB && j < kB && k < kB) {
      const int id = edge_vertex_[static_cast<size_t>(s) * kEdgesPerBrick + 3 * BrickField::local_index(i, j, k) + axis];
      assert(id >= 0);
      return vertex_offset_[s] + static_cast<uint32_t>(id);
    }
    const Eigen::Vector3i step(i >= kB, j >= kB, k >= kB);
    const int t = surface_of_brick_[padded_index(surface_[s] + step)];
    assert(t >= 0);
    const int l = BrickField::local_index(i - kB * step.x(), j - kB * step.y(), k - kB * step.z());
    const int id = edge_vertex_[static_cast<size_t>(t) * kEdgesPerBrick + 3 * l + axis];
    assert(id >= 0);
    return vertex_offset_[t] + static_cast<uint32_t>(id);
  };

  // Pass 2: place the vertices and emit the triangles at the brick's offsets.
  const float cell = field.cell_size();
  const Eigen::Vector3f origin = field.origin();
#pragma omp parallel
  {
    std::array<float, kApronNodes> apron;
#pragma omp for schedule(dynamic, 2)
    for (int s = 0; s < n; ++s) {
      // A candidate the surface missed (its range straddled iso, no edge did).
      if (vertex_offset_[s + 1] == vertex_offset_[s] && triangle_offset_[s + 1] == triangle_offset_[s]) continue;
      gather_apron(field, surface_[s], apron.data());
      const Eigen::Vector3i node0 = surface_[s] * kB;
      const int16_t* ids = edge_vertex_.data() + static_cast<size_t>(s) * kEdgesPerBrick;
      for (int k = 0; k < kB; ++k) {
        for (int j = 0; j < kB; ++j) {
          for (int i = 0; i < kB; ++i) {
            const int a = apron_index(i, j, k);
            const int l = BrickField::local_index(i, j, k);
            for (int axis = 0; axis < 3; ++axis) {
              const int id = ids[3 * l + axis];
              if (id < 0) continue;
              const int b = a + apron_step[axis];
              const float v0 = apron[a], v1 = apron[b];
              const float t = std::clamp((iso - v0) / (v1 - v0), 0.0f, 1.0f);
              Eigen::Vector3f node = (node0 + Eigen::Vector3i(i, j, k)).cast<float>();
              node[axis] += t;
              const uint32_t v = vertex_offset_[s] + static_cast<uint32_t>(id);
              out.positions[v] = origin + cell * node;
              const Eigen::Vector3f g = (1.0f - t) * gradient(apron.data(), a) + t * gradient(apron.data(), b);
              const float norm = g.norm();
              if (norm > 1e-12f) {
                out.normals[v] = -g / norm;
              } else {
                // Flat field: the edge itself, from its inside end to its outside end.
                out.normals[v] = Eigen::Vector3f::Unit(axis) * (v0 >= iso ? 1.0f : -1.0f);
              }
            }
          }
        }
      }
      const uint8_t* cases = cube_case_.data() + static_cast<size_t>(s) * BrickField::kBrickNodes;
      uint32_t* tri = out.indices.data() + static_cast<size_t>(triangle_offset_[s]) * 3;
      for (int k = 0; k < kB; ++k) {
        for (int j = 0; j < kB; ++j) {
          for (int i = 0; i < kB; ++i) {
            const uint8_t c = cases[BrickField::local_index(i, j, k)];
            if (c == 0 || c == 255) continue;
            const int8_t* edges = mc::kTriangleTable[c];
            for (int e = 0; edges[e] >= 0; ++e) {
              const mc::EdgeOwner& o = mc::kEdgeOwner[edges[e]];
              *tri++ = vertex_of(s, i + o.dx, j + o.dy, k + o.dz, o.axis);
            }
          }
        }
      }
    }
  }
  update_bounds(out);
}

}  // namespace arfluid::mesh
