// The --backend seam of the commands that mesh (mesh/surface_backend.hpp): the
// CPU backend is SurfaceMesher, bit for bit, from positions or from a
// simulation; bad options and a CUDA backend that cannot run are refused with
// a message naming --backend. (The CUDA backend's meshes against the CPU's:
// cuda/mesh/tests/test_cuda_mesh.cpp, on a GPU.)
#include <gtest/gtest.h>

#include "mesh/lattice_shapes.hpp"
#include "mesh/surface_backend.hpp"
#include "runtime/errors.hpp"
#include "sim/bench_scene.hpp"

using namespace arfluid::mesh;
using Eigen::Vector3f;

namespace {

SurfaceParams params(float s) {
  SurfaceParams p;
  p.particle_spacing = s;
  return p;
}

void expect_same_mesh(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.positions.size(), b.positions.size());
  ASSERT_EQ(a.indices, b.indices);
  for (size_t i = 0; i < a.positions.size(); ++i) {
    EXPECT_EQ(a.positions[i], b.positions[i]) << "vertex " << i;
    EXPECT_EQ(a.normals[i], b.normals[i]) << "vertex " << i;
  }
}

std::string refusal(const std::string& option) {
  try {
    pick_surface_backend(option);
  } catch (const arfluid::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SurfaceBackend, CpuIsTheSurfaceMesher) {
  const std::vector<Vector3f> ball = lattice_ball(Vector3f::Zero(), 0.1f, 0.01f);
  const SurfaceBackendPick pick = pick_surface_backend("cpu");
  EXPECT_EQ(pick.name, "cpu");
  EXPECT_TRUE(pick.note.empty());
  const std::unique_ptr<SurfaceBackend> backend = pick.factory(params(0.01f));
  EXPECT_STREQ(backend->name(), "cpu");
  Mesh via_seam, direct;
  backend->build(ball, via_seam);
  SurfaceMesher(params(0.01f)).build(ball, direct);
  ASSERT_GT(direct.triangle_count(), 1000u);
  expect_same_mesh(via_seam, direct);
  EXPECT_EQ(backend->last_stats().particles, ball.size());
  EXPECT_FLOAT_EQ(backend->params().kernel_radius, 0.02f);
}

TEST(SurfaceBackend, MeshesASimulationFromItsPositions) {
  const arfluid::sim::SceneDesc scene = arfluid::sim::bench_scene(2000);
  arfluid::sim::Simulation sim(scene, "bench scene");
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(sim.step());
  const std::unique_ptr<SurfaceBackend> backend = make_cpu_surface_backend(params(scene.particle_spacing));
  Mesh from_sim, from_positions;
  from_sim.frame_id = 7;
  backend->build(sim, from_sim);
  backend->build(sim.positions(), from_positions);
  ASSERT_GT(from_sim.triangle_count(), 100u);
  expect_same_mesh(from_sim, from_positions);
  EXPECT_EQ(from_sim.frame_id, 7u);  // the stamps are the caller's
}

TEST(SurfaceBackend, RefusesWhatItCannotRun) {
  EXPECT_NE(refusal("gpu").find("--backend: must be cpu, cuda or auto, got 'gpu'"), std::string::npos) << refusal("gpu");
  const SurfaceBackendPick automatic = pick_surface_backend("auto");
  if (automatic.name == "cuda") GTEST_SKIP() << "a CUDA device is present: the refusal of --backend cuda is not reachable";
  EXPECT_EQ(automatic.name, "cpu");
  const std::string why = refusal("cuda");
  EXPECT_EQ(why.rfind("--backend cuda: ", 0), 0u) << why;
#if ARFLUID_HAVE_CUDA
  EXPECT_NE(why.find("no CUDA device"), std::string::npos) << why;
  EXPECT_NE(automatic.note.find("meshing on the CPU"), std::string::npos) << automatic.note;
#else
  EXPECT_NE(why.find("no CUDA backend in this build"), std::string::npos) << why;
  EXPECT_TRUE(automatic.note.empty());
#endif
}

TEST(SurfaceBackend, RefusesBadParameters) {
  EXPECT_THROW(make_cpu_surface_backend(SurfaceParams{}), std::invalid_argument);
}
