// Marching cubes on hand-made fields: the tables are self-consistent, every
// one of the 256 cube cases closes into an outward-wound edge-manifold, random
// fields across sparse brick boundaries stay watertight with one vertex per
// crossed edge, a sampled sphere comes out round with radial normals, and the
// result does not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "mesh/brick_field.hpp"
#include "mesh/marching_cubes.hpp"
#include "mesh/marching_cubes_tables.hpp"
#include "mesh/mesh_measures.hpp"

using namespace arfluid::mesh;
using Eigen::Vector3f;
using Eigen::Vector3i;

namespace {

// Every brick of a dims-sized lattice active, all values 0.
BrickField full_field(const Vector3i& brick_dims, float cell = 1.0f) {
  BrickField f;
  f.reset(Vector3f::Zero(), cell, brick_dims);
  for (int k = 0; k < brick_dims.z(); ++k)
    for (int j = 0; j < brick_dims.y(); ++j)
      for (int i = 0; i < brick_dims.x(); ++i) f.activate_brick({i, j, k});
  f.allocate();
  return f;
}

void finish(BrickField& f) {
  for (int s = 0; s < f.active_count(); ++s) f.update_range(s);
}

// Sum over vertices of normal . face-normal direction must be positive for each vertex.
size_t vertices_against_faces(const Mesh& m) {
  std::vector<Vector3f> face_sum(m.positions.size(), Vector3f::Zero());
  for (size_t t = 0; t < m.indices.size(); t += 3) {
    const Vector3f n = (m.positions[m.indices[t + 1]] - m.positions[m.indices[t]])
                           .cross(m.positions[m.indices[t + 2]] - m.positions[m.indices[t]]);
    for (int e = 0; e < 3; ++e) face_sum[m.indices[t + e]] += n;
  }
  size_t bad = 0;
  for (size_t v = 0; v < m.positions.size(); ++v) bad += face_sum[v].dot(m.normals[v]) <= 0.0f;
  return bad;
}

}  // namespace

TEST(MarchingCubesTables, TrianglesUseExactlyTheCrossedEdges) {
  for (int c = 0; c < 256; ++c) {
    uint16_t used = 0;
    int k = 0;
    for (; k < 16 && mc::kTriangleTable[c][k] >= 0; ++k) used = static_cast<uint16_t>(used | (1u << mc::kTriangleTable[c][k]));
    EXPECT_EQ(k % 3, 0) << "case " << c;
    EXPECT_EQ(used, mc::kEdgeTable[c]) << "case " << c;
    EXPECT_EQ(mc::kTriangleCount[c], k / 3) << "case " << c;
    for (; k < 16; ++k) EXPECT_EQ(mc::kTriangleTable[c][k], -1) << "case " << c;
  }
}

TEST(MarchingCubesTables, EdgeOwnersMatchEdgeCorners) {
  for (int e = 0; e < 12; ++e) {
    const auto& a = mc::kCornerOffset[mc::kEdgeCorners[e][0]];
    const auto& b = mc::kCornerOffset[mc::kEdgeCorners[e][1]];
    const mc::EdgeOwner& o = mc::kEdgeOwner[e];
    const int lo[3] = {std::min(a[0], b[0]), std::min(a[1], b[1]), std::min(a[2], b[2])};
    EXPECT_EQ(o.dx, lo[0]);
    EXPECT_EQ(o.dy, lo[1]);
    EXPECT_EQ(o.dz, lo[2]);
    EXPECT_EQ(a[o.axis] + b[o.axis], 1) << "edge " << e << " runs along its axis";
  }
}

TEST(MarchingCubes, EveryCubeCaseClosesOutwardAndManifold) {
  MarchingCubes mc;
  Mesh m;
  for (int c = 0; c < 256; ++c) {
    BrickField f = full_field({1, 1, 1});
    for (int corner = 0; corner < 8; ++corner) {
      const auto& o = mc::kCornerOffset[corner];
      // Bit set = outside, as in the tables; inside corners get 1, outside 0.
      f.set(3 + o[0], 3 + o[1], 3 + o[2], (c >> corner) & 1 ? 0.0f : 1.0f);
    }
    finish(f);
    mc.run(f, 0.5f, m);
    if (c == 255) {
      EXPECT_TRUE(m.indices.empty());
      continue;
    }
    const EdgeReport r = check_edges(m);
    EXPECT_TRUE(r.closed_manifold()) << "case " << c << ": boundary " << r.boundary_edges << " non-manifold "
                                     << r.non_manifold_edges << " misoriented " << r.misoriented_edges;
    EXPECT_GT(enclosed_volume(m), 0.0) << "case " << c << " winds inward";
    EXPECT_EQ(vertices_against_faces(m), 0u) << "case " << c << ": a gradient normal points inward";
  }
}

TEST(MarchingCubes, RandomSparseFieldIsWatertightWithSharedVertices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  MarchingCubes mc;
  Mesh m;
  for (int trial = 0; trial < 4; ++trial) {
    // A 3x3x3-brick lattice with a random subset of bricks stored: the surface
    // crosses stored/unstored and brick/brick boundaries everywhere.
    BrickField f;
    f.reset(Vector3f(0.1f, -2.0f, 3.0f), 0.25f, {3, 3, 3});
    for (int b = 0; b < 27; ++b) {
      if (u(rng) < 0.6f) f.activate_brick({b % 3, (b / 3) % 3, b / 9});
    }
    f.allocate();
    for (int s = 0; s < f.active_count(); ++s) {
      float* v = f.values(s);
      for (int n = 0; n < BrickField::kBrickNodes; ++n) v[n] = u(rng);
    }
    finish(f);
    mc.run(f, 0.5f, m);
    ASSERT_FALSE(m.indices.empty());
    const EdgeReport r = check_edges(m);
    EXPECT_TRUE(r.closed_manifold()) << "trial " << trial << ": boundary " << r.boundary_edges << " non-manifold "
                                     << r.non_manifold_edges << " misoriented " << r.misoriented_edges;
    // One vertex per crossed lattice edge, counted by brute force (the lattice
    // plus one node beyond it on every side, where everything reads 0).
    size_t crossed = 0;
    const Vector3i n = f.node_dims();
    for (int k = -1; k <= n.z(); ++k)
      for (int j = -1; j <= n.y(); ++j)
        for (int i = -1; i <= n.x(); ++i) {
          const bool in = f.at(i, j, k) >= 0.5f;
          crossed += in != (f.at(i + 1, j, k) >= 0.5f);
          crossed += in != (f.at(i, j + 1, k) >= 0.5f);
          crossed += in != (f.at(i, j, k + 1) >= 0.5f);
        }
    EXPECT_EQ(m.positions.size(), crossed);
    EXPECT_EQ(m.normals.size(), m.positions.size());
    for (const Vector3f& nrm : m.normals) EXPECT_NEAR(nrm.norm(), 1.0f, 1e-4f);
    for (const Vector3f& p : m.positions) EXPECT_TRUE(m.bounds.contains(p));
  }
}

TEST(MarchingCubes, SampledSphereIsRoundWithRadialNormals) {
  // f = 1 - |x - c| / (2R): the iso-surface f = 0.5 is the sphere of radius R.
  const float cell = 0.1f, radius = 1.3f;
  BrickField f = full_field({4, 4, 4}, cell);
  const Vector3f centre = Vector3f::Constant(1.61f);
  const Vector3i n = f.node_dims();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Vector3f p = f.origin() + cell * Vector3f(i, j, k);
        f.set(i, j, k, std::max(0.0f, 1.0f - (p - centre).norm() / (2.0f * radius)));
      }
  finish(f);
  MarchingCubes mc;
  Mesh m;
  mc.run(f, 0.5f, m);
  EXPECT_TRUE(check_edges(m).closed_manifold());
  for (size_t v = 0; v < m.positions.size(); ++v) {
    const Vector3f r = m.positions[v] - centre;
    EXPECT_NEAR(r.norm(), radius, 0.01f * radius);
    EXPECT_GT(m.normals[v].dot(r.normalized()), 0.995f);
  }
  const double volume = 4.0 / 3.0 * M_PI * std::pow(radius, 3);
  EXPECT_NEAR(enclosed_volume(m), volume, 0.01 * volume);
  EXPECT_NEAR(surface_area(m), 4.0 * M_PI * radius * radius, 0.01 * 4.0 * M_PI * radius * radius);
}

#ifdef _OPENMP
TEST(MarchingCubes, SameMeshForAnyThreadCount) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  BrickField f = full_field({3, 2, 2});
  for (int s = 0; s < f.active_count(); ++s) {
    for (int i = 0; i < BrickField::kBrickNodes; ++i) f.values(s)[i] = u(rng);
  }
  finish(f);
  MarchingCubes mc;
  Mesh one, two;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  mc.run(f, 0.5f, one);
  omp_set_num_threads(std::max(2, threads));
  mc.run(f, 0.5f, two);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.positions, two.positions);
  EXPECT_EQ(one.normals, two.normals);
  EXPECT_EQ(one.indices, two.indices);
}
#endif

TEST(MarchingCubes, RejectsNonPositiveIso) {
  BrickField f = full_field({1, 1, 1});
  finish(f);
  MarchingCubes mc;
  Mesh m;
  EXPECT_THROW(mc.run(f, 0.0f, m), std::invalid_argument);
}
