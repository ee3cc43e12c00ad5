// The GPU surface against the CPU one on the same particles (issue 14): area
// and enclosed volume within 1 %, the same vertex and triangle counts (the
// same lattice, numbering and tables; only the rounding of the field's sums
// may differ), a closed outward manifold, the same bits on a second run, and
// the sim's particles meshed straight from the CUDA backend's device copy.
// Skipped with CUDA's reason where there is no GPU.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include <cuda_runtime_api.h>

#include "cuda/mesh/surface_mesher.hpp"
#include "cuda/sim/cuda_backend.hpp"
#include "cuda/tests/require_gpu.hpp"
#include "mesh/lattice_shapes.hpp"
#include "mesh/mesh_measures.hpp"
#include "mesh/surface_backend.hpp"
#include "mesh/surface_mesher.hpp"
#include "sim/simulation.hpp"
#include "sim/tests/validation.hpp"

using arfluid::cuda::mesh::CudaSurfaceMesher;
using arfluid::mesh::Mesh;
using arfluid::mesh::SurfaceMesher;
using arfluid::mesh::SurfaceParams;
using Eigen::Vector3f;

namespace {

constexpr float kS = 0.01f;

SurfaceParams params(float spacing = kS) {
  SurfaceParams p;
  p.particle_spacing = spacing;
  return p;
}

// The bounds the GPU reduced on the device are the host's box of the same vertices, exactly.
void expect_bounds_of_positions(const Mesh& m, const char* what) {
  Mesh host;
  host.positions = m.positions;
  arfluid::mesh::update_bounds(host);
  EXPECT_EQ(m.bounds.min(), host.bounds.min()) << what << ": bounds";
  EXPECT_EQ(m.bounds.max(), host.bounds.max()) << what << ": bounds";
}

// Whether the memory at p is page-locked host memory (the mesh's one-copy download).
bool pinned(const void* p) {
  cudaPointerAttributes a{};
  return cudaPointerGetAttributes(&a, p) == cudaSuccess && a.type == cudaMemoryTypeHost;
}

// Both meshes of one particle set: counts, area, volume, and (counts equal) the
// largest vertex distance, printed; the bounds of the issue checked.
void expect_same_surface(const Mesh& cpu, const Mesh& gpu, const char* what, float cell) {
  const double area_c = arfluid::mesh::surface_area(cpu), area_g = arfluid::mesh::surface_area(gpu);
  const double vol_c = arfluid::mesh::enclosed_volume(cpu), vol_g = arfluid::mesh::enclosed_volume(gpu);
  float worst = 0;
  if (cpu.positions.size() == gpu.positions.size()) {
    for (size_t v = 0; v < cpu.positions.size(); ++v) worst = std::max(worst, (cpu.positions[v] - gpu.positions[v]).norm());
  }
  std::printf("%s: vertices cpu %zu gpu %zu, triangles cpu %zu gpu %zu, area gpu/cpu %.6f, volume gpu/cpu %.6f, "
              "largest vertex distance %.3g cells\n",
              what, cpu.positions.size(), gpu.positions.size(), cpu.triangle_count(), gpu.triangle_count(),
              area_g / area_c, vol_g / vol_c, worst / cell);
  ASSERT_GT(cpu.triangle_count(), 0u) << what;
  EXPECT_NEAR(area_g, area_c, 0.01 * area_c) << what << ": area";
  EXPECT_NEAR(vol_g, vol_c, 0.01 * std::abs(vol_c)) << what << ": enclosed volume";
  const double tolerance = 1e-3 * static_cast<double>(cpu.positions.size()) + 8;
  EXPECT_NEAR(static_cast<double>(gpu.positions.size()), static_cast<double>(cpu.positions.size()), tolerance) << what;
  EXPECT_NEAR(static_cast<double>(gpu.triangle_count()), static_cast<double>(cpu.triangle_count()), 2 * tolerance) << what;
  const arfluid::mesh::EdgeReport edges = arfluid::mesh::check_edges(gpu);
  EXPECT_TRUE(edges.closed_manifold()) << what << ": boundary " << edges.boundary_edges << ", non-manifold "
                                       << edges.non_manifold_edges << ", misoriented " << edges.misoriented_edges;
  EXPECT_TRUE(gpu.bounds.contains(cpu.bounds.center())) << what;
  expect_bounds_of_positions(gpu, what);
  for (const Vector3f& n : gpu.normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-4f) << what << ": unit normals";
}

void mesh_both(const std::vector<Vector3f>& particles, const SurfaceParams& p, const char* what) {
  SurfaceMesher cpu(p);
  CudaSurfaceMesher gpu(p);
  Mesh a, b;
  cpu.build(particles, a);
  gpu.build(particles, b);
  EXPECT_EQ(gpu.last_stats().particles, cpu.last_stats().particles) << what;
  EXPECT_EQ(gpu.last_stats().surface_bricks, cpu.last_stats().surface_bricks) << what;
  EXPECT_EQ(gpu.last_stats().box_nodes, cpu.last_stats().box_nodes) << what;
  expect_same_surface(a, b, what, cpu.params().cell_size);
}

// The particles of the validation dam break after `steps` scene steps (CPU).
std::vector<Vector3f> dam_break_particles(int steps) {
  arfluid::sim::Simulation sim(arfluid::sim::validation::dam_break(), "dam break");
  for (int k = 0; k < steps; ++k) EXPECT_TRUE(sim.step());
  return {sim.positions().begin(), sim.positions().end()};
}

}  // namespace

TEST(CudaMesh, BallAgreesWithCpu) {
  REQUIRE_GPU();
  mesh_both(arfluid::mesh::lattice_ball(Vector3f(0.013f, -0.02f, 0.5f), 8 * kS, kS), params(), "ball");
}

TEST(CudaMesh, TwoDropsAndASheetAgreeWithCpu) {
  REQUIRE_GPU();
  const float r = 5 * kS;
  std::vector<Vector3f> drops = arfluid::mesh::lattice_ball(Vector3f::Zero(), r, kS);
  const std::vector<Vector3f> second = arfluid::mesh::lattice_ball(Vector3f(2 * r + 7 * kS, 0, 0), r, kS);
  drops.insert(drops.end(), second.begin(), second.end());
  mesh_both(drops, params(), "two drops");
  // One particle layer: c ~ 0.57 on its mid-plane, close to T, the case most sensitive to the sums.
  const std::vector<Vector3f> sheet = arfluid::mesh::lattice_fill(Vector3f::Zero(), Vector3f(24 * kS, 24 * kS, 0.0f), kS,
                                                                  [](const Vector3f&) { return true; });
  mesh_both(sheet, params(), "one-layer sheet");
}

// A splashing liquid, with the options on (speck removal and smoothing run on the host after either).
TEST(CudaMesh, DamBreakParticlesAgreeWithCpu) {
  REQUIRE_GPU();
  const std::vector<Vector3f> particles = dam_break_particles(60);
  mesh_both(particles, params(), "dam break at 0.25 s");
  SurfaceParams p = params();
  p.taubin_steps = 4;
  p.min_component_triangles = 40;
  mesh_both(particles, p, "dam break at 0.25 s, specks removed and smoothed");
}

TEST(CudaMesh, NonFiniteParticlesAreSkippedAndNoneGiveAnEmptyMesh) {
  REQUIRE_GPU();
  CudaSurfaceMesher gpu(params());
  std::vector<Vector3f> ball = arfluid::mesh::lattice_ball(Vector3f::Zero(), 6 * kS, kS);
  Mesh clean, dirty, empty;
  gpu.build(ball, clean);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  ball.insert(ball.begin() + 10, Vector3f(nan, 0, 0));
  ball.push_back(Vector3f(0, inf, 0));
  gpu.build(ball, dirty);
  EXPECT_EQ(gpu.last_stats().particles, ball.size() - 2);
  ASSERT_EQ(dirty.positions.size(), clean.positions.size());
  ASSERT_EQ(dirty.indices, clean.indices);
  gpu.build(std::vector<Vector3f>{}, empty);
  EXPECT_EQ(empty.triangle_count(), 0u);
  gpu.build(std::vector<Vector3f>{Vector3f(nan, nan, nan)}, empty);
  EXPECT_EQ(empty.triangle_count(), 0u);
  // Too wide to mesh: the CPU's refusal.
  EXPECT_THROW(gpu.build(std::vector<Vector3f>{Vector3f::Zero(), Vector3f::Constant(1000.0f)}, empty), std::length_error);
}

// No atomics in the sums (the box's integer atomicMax is order-free): a second build gives the same bits.
TEST(CudaMesh, SameParticlesTwiceIsBitIdentical) {
  REQUIRE_GPU();
  const std::vector<Vector3f> particles = dam_break_particles(40);
  CudaSurfaceMesher gpu(params());
  Mesh a, b;
  gpu.build(particles, a);
  gpu.build(particles, b);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  ASSERT_GT(a.positions.size(), 0u);
  EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vector3f)), 0);
  EXPECT_EQ(std::memcmp(a.normals.data(), b.normals.data(), a.normals.size() * sizeof(Vector3f)), 0);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(std::memcmp(&a.bounds, &b.bounds, sizeof a.bounds), 0) << "bounds (integer atomics: order-free)";
}

// The sim on the GPU, its particles meshed where they are: the same surface as
// the CPU mesher makes of the same particles downloaded.
TEST(CudaMesh, MeshesTheCudaBackendsParticlesOnTheDevice) {
  REQUIRE_GPU();
  arfluid::sim::Simulation sim(arfluid::sim::validation::dam_break(), "dam break", arfluid::cuda::sim::make_cuda_backend);
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(sim.step());
  const auto& backend = dynamic_cast<const arfluid::cuda::sim::CudaBackend&>(sim.backend());
  CudaSurfaceMesher gpu(params());
  SurfaceMesher cpu(params());
  Mesh a, b;
  gpu.build_device(backend.device_positions(), static_cast<int>(sim.particle_count()), b);
  cpu.build(sim.positions(), a);
  expect_same_surface(a, b, "CUDA sim's dam break at 0.25 s, meshed on the device", cpu.params().cell_size);
}

// The same through the --backend seam (mesh/surface_backend.hpp) that `arfluid
// sim --mesh` and `run` use: a CUDA simulation meshed on the device, a CPU one
// from its host positions; both the CPU mesher's surface.
TEST(CudaMesh, SurfaceBackendMeshesEitherSimulation) {
  REQUIRE_GPU();
  const arfluid::mesh::SurfaceBackendPick pick = arfluid::mesh::pick_surface_backend("auto");
  ASSERT_EQ(pick.name, "cuda");
  const std::unique_ptr<arfluid::mesh::SurfaceBackend> gpu = pick.factory(params());
  EXPECT_STREQ(gpu->name(), "cuda");
  SurfaceMesher cpu(params());
  for (const bool on_gpu : {true, false}) {
    arfluid::sim::Simulation sim(arfluid::sim::validation::dam_break(), "dam break",
                                 on_gpu ? arfluid::sim::BackendFactory(arfluid::cuda::sim::make_cuda_backend)
                                        : arfluid::sim::BackendFactory());
    for (int k = 0; k < 30; ++k) ASSERT_TRUE(sim.step());
    Mesh a, b;
    gpu->build(sim, b);
    cpu.build(sim.positions(), a);
    expect_same_surface(a, b, on_gpu ? "seam, CUDA sim" : "seam, CPU sim", cpu.params().cell_size);
    EXPECT_EQ(gpu->last_stats().particles, sim.particle_count());
  }
}

// The mesh lands in the Mesh's own arrays, pinned, in one copy; a reused Mesh
// keeps them (no allocation a build once sizes settle), and a Mesh the CPU
// mesher filled (plain memory) is moved to pinned arrays with the same result.
TEST(CudaMesh, MeshArraysArePinnedAndKeptBetweenBuilds) {
  REQUIRE_GPU();
  const std::vector<Vector3f> particles = dam_break_particles(40);
  CudaSurfaceMesher gpu(params());
  SurfaceMesher cpu(params());
  Mesh m, fresh;
  gpu.build(particles, m);
  ASSERT_GT(m.triangle_count(), 0u);
  EXPECT_TRUE(pinned(m.positions.data()) && pinned(m.normals.data()) && pinned(m.indices.data()));
  const void* before[3] = {m.positions.data(), m.normals.data(), m.indices.data()};
  gpu.build(particles, m);
  EXPECT_EQ(m.positions.data(), before[0]);
  EXPECT_EQ(m.normals.data(), before[1]);
  EXPECT_EQ(m.indices.data(), before[2]);
  Mesh from_cpu;
  cpu.build(particles, from_cpu);
  EXPECT_FALSE(pinned(from_cpu.positions.data()));
  gpu.build(particles, from_cpu);
  gpu.build(particles, fresh);
  EXPECT_TRUE(pinned(from_cpu.positions.data()) && pinned(from_cpu.normals.data()) && pinned(from_cpu.indices.data()));
  ASSERT_EQ(from_cpu.positions.size(), fresh.positions.size());
  EXPECT_EQ(std::memcmp(from_cpu.positions.data(), fresh.positions.data(), fresh.positions.size() * sizeof(Vector3f)), 0);
  EXPECT_EQ(std::memcmp(from_cpu.normals.data(), fresh.normals.data(), fresh.normals.size() * sizeof(Vector3f)), 0);
  EXPECT_EQ(from_cpu.indices, fresh.indices);
  EXPECT_EQ(from_cpu.bounds.min(), fresh.bounds.min());
  EXPECT_EQ(from_cpu.bounds.max(), fresh.bounds.max());
  // A copy is the user's own plain memory; the pinned arrays are freed with their Mesh (cudaFreeHost).
  const Mesh copy = m;
  EXPECT_FALSE(pinned(copy.positions.data()));
  EXPECT_EQ(copy.indices, m.indices);
}
