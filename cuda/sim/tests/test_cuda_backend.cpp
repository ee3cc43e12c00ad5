// The CUDA backend against the CPU one and against itself, on the GPU machine:
// the same scenes agree (positions over the first steps, bulk figures after
// many), a run is bit-identical to the next, no particle ends inside a solid.
// Where there is no usable device every GPU test is skipped with CUDA's reason
// (and says so), and --backend picks the CPU for auto and refuses cuda.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cuda/tests/require_gpu.hpp"
#include "cuda/sim/clavet2005.hpp"
#include "cuda/sim/cuda_backend.hpp"
#include "runtime/errors.hpp"
#include "sim/backend_choice.hpp"
#include "sim/cpu_backend.hpp"
#include "sim/simulation.hpp"
#include "sim/tests/surface_tension_checks.hpp"
#include "sim/tests/validation.hpp"

using namespace arfluid::sim;
using namespace arfluid::sim::validation;
using Eigen::Vector3f;

namespace {

void run_steps(Simulation& sim, int steps) {
  for (int k = 0; k < steps; ++k) {
    sim.drive_solids_by_path();
    ASSERT_TRUE(sim.step()) << sim.backend().name() << ": NaN at step " << k + 1;
  }
}

// Positions and velocities by stable id.
struct ById {
  std::vector<Vector3f> x, v;
  std::vector<float> density;
};

ById by_id(const Simulation& sim) {
  ById out;
  for (uint32_t id = 0; id < sim.particle_count(); ++id) {
    const uint32_t i = sim.index_of_id(id);
    out.x.push_back(sim.positions()[i]);
    out.v.push_back(sim.velocities()[i]);
    out.density.push_back(sim.densities()[i]);
  }
  return out;
}

// Two runs' positions and velocities (and, with `densities`, densities) bit
// for bit; `what` names the comparison in the failure messages.
void expect_same_bits(const ById& a, const ById& b, const std::string& what, bool densities) {
  const std::string of = what.empty() ? "" : ", " + what;
  EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(Vector3f)), 0) << "positions" << of;
  EXPECT_EQ(std::memcmp(a.v.data(), b.v.data(), a.v.size() * sizeof(Vector3f)), 0) << "velocities" << of;
  if (densities) {
    EXPECT_EQ(std::memcmp(a.density.data(), b.density.data(), a.density.size() * sizeof(float)), 0)
        << "densities" << of;
  }
}

struct Bulk {
  double mean_density = 0, kinetic_energy = 0, front = 0;
  Vector3f centre = Vector3f::Zero();
};

Bulk bulk(const Simulation& sim) {
  Bulk b;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < sim.particle_count(); ++i) {
    b.mean_density += sim.densities()[i];
    b.kinetic_energy += 0.5 * sim.velocities()[i].squaredNorm();
    b.front = std::max(b.front, static_cast<double>(sim.positions()[i].x()));
    c += sim.positions()[i].cast<double>();
  }
  b.mean_density /= sim.particle_count();
  b.centre = (c / sim.particle_count()).cast<float>();
  return b;
}

}  // namespace

// Over the first steps the two backends integrate the same equations and
// differ only in the order their sums are added: positions agree to far
// below a spacing.
TEST(CudaSim, FirstStepsAgreeWithCpu) {
  REQUIRE_GPU();
  for (const SceneDesc& scene : {dam_break(), dam_break_with_turning_box()}) {
    Simulation cpu(scene, "cpu");
    Simulation gpu(scene, "gpu", arfluid::cuda::sim::make_cuda_backend);
    ASSERT_EQ(cpu.particle_count(), gpu.particle_count());
    const ById a0 = by_id(cpu), b0 = by_id(gpu);
    float density0 = 0;
    for (size_t i = 0; i < a0.density.size(); ++i) density0 = std::max(density0, std::abs(a0.density[i] - b0.density[i]));
    EXPECT_LT(density0, 1e-4f * cpu.parameters().rest_density) << "initial densities";
    run_steps(cpu, 6);
    run_steps(gpu, 6);
    EXPECT_EQ(cpu.last_step().substeps, gpu.last_step().substeps);
    const ById a = by_id(cpu), b = by_id(gpu);
    float worst = 0, moved = 0;
    for (size_t i = 0; i < a.x.size(); ++i) {
      worst = std::max(worst, (a.x[i] - b.x[i]).norm());
      moved = std::max(moved, (a.x[i] - a0.x[i]).norm());
    }
    std::printf("first 6 steps (%zu particles, %zu solids): largest CPU-GPU position difference %.3g m, largest motion %.3g m\n",
                a.x.size(), scene.solids.size(), worst, moved);
    EXPECT_GT(moved, 0.1f * scene.particle_spacing) << "nothing moved: the comparison would prove nothing";
    EXPECT_LT(worst, 1e-3f * scene.particle_spacing);
  }
}

// The dam break on both backends after `steps` scene steps: mean density,
// centre of mass (against the tank's length) and the front within the given
// fractions of the CPU's. The kinetic energy of a splashing flow is not a
// number two rounding orders share: a velocity change of 1 µm/s at the start,
// far below any one step's rounding, moves the CPU's own energy by 3 % after
// 240 steps and 7 % after 1 000 (profiling/cuda.md). So the GPU's energy is
// held to the CPU's own spread: the CPU run again with such kicks of 1 µm/s
// and 10 µm/s, and the GPU within 1.5 times the farthest of them from the
// CPU's, or within energy_tol where that is wider.
namespace {

double kicked_kinetic_energy(int steps, float kick) {
  Simulation cpu(dam_break(), "cpu");
  cpu.add_velocity([kick](const Vector3f& x) { return Vector3f(kick * std::sin(1000.0f * x.z()), 0, 0); });
  run_steps(cpu, steps);
  return bulk(cpu).kinetic_energy;
}

void expect_dam_break_bulk_agrees(int steps, double density_tol, double energy_tol, double front_tol) {
  Simulation cpu(dam_break(), "cpu");
  Simulation gpu(dam_break(), "gpu", arfluid::cuda::sim::make_cuda_backend);
  run_steps(cpu, steps);
  run_steps(gpu, steps);
  const Bulk a = bulk(cpu), b = bulk(gpu);
  double spread = 0;
  for (float kick : {1e-6f, 1e-5f}) spread = std::max(spread, std::abs(kicked_kinetic_energy(steps, kick) - a.kinetic_energy));
  std::printf("dam break after %d steps: mean density cpu %.5f gpu %.5f; KE cpu %.5g gpu %.5g (cpu kicked by 1-10 um/s: "
              "within %.3g); front cpu %.4f gpu %.4f; centre cpu (%.4f %.4f %.4f) gpu (%.4f %.4f %.4f)\n",
              steps, a.mean_density, b.mean_density, a.kinetic_energy, b.kinetic_energy, spread, a.front, b.front,
              a.centre.x(), a.centre.y(), a.centre.z(), b.centre.x(), b.centre.y(), b.centre.z());
  EXPECT_NEAR(b.mean_density, a.mean_density, density_tol * a.mean_density);
  EXPECT_NEAR(b.kinetic_energy, a.kinetic_energy, std::max(energy_tol * a.kinetic_energy, 1.5 * spread));
  EXPECT_LT((a.centre - b.centre).norm(), 0.01f * 0.6f) << "centre of mass, against the tank's length";
  EXPECT_NEAR(b.front, a.front, front_tol * a.front);
}

}  // namespace

// After a second of a dam break (240 steps) the flows have parted at the
// level of single particles (rounding grows in a splash), but the bulk agrees.
TEST(CudaSim, DamBreakBulkAgreesWithCpu) {
  REQUIRE_GPU();
  expect_dam_break_bulk_agrees(240, 0.01, 0.1, 0.02);
}

// Issue 14's bulk check: after 1 000 steps (4.2 s, the column fallen and
// sloshing) mean density, centre of mass and the front within 1 %, the
// kinetic energy within the CPU's own spread (above).
TEST(CudaSim, DamBreakBulkAgreesWithCpuAfter1000Steps) {
  REQUIRE_GPU();
  expect_dam_break_bulk_agrees(1000, 0.01, 0.01, 0.01);
}

// The CPU's validation checks (sim/tests/validation.hpp) on the GPU.
TEST(CudaSim, DamBreakFrontMatchesMartinMoyce1952) {
  REQUIRE_GPU();
  dam_break_front_matches_martin_moyce_1952(arfluid::cuda::sim::make_cuda_backend);
}
TEST(CudaSim, TankAtRestSettles) {
  REQUIRE_GPU();
  tank_at_rest_settles(arfluid::cuda::sim::make_cuda_backend);
}
TEST(CudaSim, DropCubeRelaxesTowardsASphere) {
  REQUIRE_GPU();
  drop_cube_relaxes_towards_a_sphere(arfluid::cuda::sim::make_cuda_backend);
}
TEST(CudaSim, BallDrivenThroughTankNeverPenetrated) {
  REQUIRE_GPU();
  ball_driven_through_tank_never_penetrated(arfluid::cuda::sim::make_cuda_backend);
}
TEST(CudaSim, BallPushedThroughWallAndFloorLeavesNoParticleInside) {
  REQUIRE_GPU();
  ball_pushed_through_wall_leaves_no_particle_inside(arfluid::cuda::sim::make_cuda_backend);
}

// Surface tension and adhesion (issue 16) on the GPU: the CPU's checks, the same bounds.
TEST(CudaSim, OscillatingDropR1cmAt1mmHasRayleighsPeriod) {
  REQUIRE_GPU();
  arfluid::sim::surface_tension_checks::expect_rayleigh_period(0.01f, 0.001f, arfluid::cuda::sim::make_cuda_backend);
}
TEST(CudaSim, OscillatingDropR1Point5cmAt1Point5mmHasRayleighsPeriod) {
  REQUIRE_GPU();
  arfluid::sim::surface_tension_checks::expect_rayleigh_period(0.015f, 0.0015f, arfluid::cuda::sim::make_cuda_backend);
}
TEST(CudaSim, CubeRelaxesToASphereLosingNoParticle) {
  REQUIRE_GPU();
  arfluid::sim::surface_tension_checks::cube_relaxes_to_a_sphere_losing_no_particle(arfluid::cuda::sim::make_cuda_backend);
}

// Particles at one point (closer than 1e-5 h) have no direction between
// them; every pass takes ±z for such a pair (unit_or_z, clavet2005.cu),
// which the GPU's viscosity reaches only by running a particle's pairs a
// second time (UnitNotingNear). Some particles of the dam break are put onto
// a neighbour's point before the first step, on both backends, the two moving
// towards each other along that z (+z the way to the higher index: both
// backends sort stably, so the pair keeps its fill order), so that the
// viscosity's first pass acts on the pair; over the first steps each pair
// parts as on the CPU. (The first prediction parts the pair by far more than
// 1e-5 h, so the relaxation, which calls unit_or_z directly, meets no such
// pair here.) A pair is compared by its midpoint and its separation, every
// other particle by its position.
TEST(CudaSim, ParticlesAtOnePointPartAsOnTheCpu) {
  REQUIRE_GPU();
  constexpr size_t kEvery = 97;  // particle k·97 onto particle k·97 + 1
  auto at_one_point = [](BackendFactory make) {
    return [make](const SolverSetup& setup) {
      for (size_t k = 0; k + 1 < setup.state.x.size(); k += kEvery) {
        setup.state.x[k] = setup.state.x[k + 1];
        setup.state.v[k] = Vector3f(0, 0, 0.2f);
        setup.state.v[k + 1] = Vector3f(0, 0, -0.2f);
      }
      return make(setup);
    };
  };
  const SceneDesc scene = dam_break();
  Simulation cpu(scene, "cpu", at_one_point(make_cpu_backend));
  Simulation gpu(scene, "gpu", at_one_point(arfluid::cuda::sim::make_cuda_backend));
  const ById a0 = by_id(cpu), b0 = by_id(gpu);
  size_t pairs = 0;
  for (size_t k = 0; k + 1 < a0.x.size(); k += kEvery) pairs += a0.x[k] == a0.x[k + 1] && b0.x[k] == b0.x[k + 1];
  ASSERT_GT(pairs, 5u) << "no particles at one point: the test would prove nothing";
  run_steps(cpu, 3);
  run_steps(gpu, 3);
  const ById a = by_id(cpu), b = by_id(gpu);
  float worst = 0, parted = INFINITY, pair_worst = 0;
  for (size_t i = 0; i < a.x.size(); ++i) {
    if (i % kEvery == 0 && i + 1 < a.x.size()) {
      const float sa = (a.x[i] - a.x[i + 1]).norm(), sb = (b.x[i] - b.x[i + 1]).norm();
      parted = std::min({parted, sa, sb});
      pair_worst = std::max({pair_worst, std::abs(sa - sb), (0.5f * (a.x[i] + a.x[i + 1] - b.x[i] - b.x[i + 1])).norm()});
    } else if (i % kEvery != 1) {
      worst = std::max(worst, (a.x[i] - b.x[i]).norm());
    }
  }
  std::printf("%zu pairs at one point, 3 steps: smallest separation %.3g m; CPU-GPU: pairs %.3g m, others %.3g m\n", pairs,
              parted, pair_worst, worst);
  EXPECT_GT(parted, 0.01f * scene.particle_spacing) << "a pair at one point did not part";
  EXPECT_LT(pair_worst, 1e-3f * scene.particle_spacing);
  EXPECT_LT(worst, 1e-3f * scene.particle_spacing);
}

// Gathers in a sorted order and integer reductions: the same bits every run.
TEST(CudaSim, SameSceneTwiceIsBitIdentical) {
  REQUIRE_GPU();
  auto run = [] {
    Simulation gpu(dam_break_with_turning_box(), "gpu", arfluid::cuda::sim::make_cuda_backend);
    run_steps(gpu, 40);
    return by_id(gpu);
  };
  const ById a = run(), b = run();
  ASSERT_EQ(a.x.size(), b.x.size());
  expect_same_bits(a, b, "", true);
}

// The close lists (cuda/sim/close_lists.cuh) hold every pair within h, in
// the grid's order: reading them gives the grid search's bits. A pair missing
// from a list, or one out of order, would change them. The run has passes
// where some particle moved too far for the lists to hold for everyone; in
// those, most particles still read their lists (the movers' marks), and the
// bits must still be the grid's.
TEST(CudaSim, CloseListsGiveTheGridSearchesBits) {
  REQUIRE_GPU();
  using arfluid::cuda::sim::CudaBackend;
  struct Layout {
    int cells_per_h, x_splits;
  };
  for (const Layout layout : {Layout{1, 1}, Layout{2, 1}, Layout{1, 2}}) {
    arfluid::cuda::sim::CudaOptions options;
    options.cells_per_h = layout.cells_per_h;
    options.x_splits = layout.x_splits;
    const std::string name =
        "cells of h/" + std::to_string(layout.cells_per_h) + ", split in " + std::to_string(layout.x_splits) + " along x";
    CudaBackend::ListState state;
    auto run = [&](bool lists) {
      Simulation gpu(dam_break_with_turning_box(), "gpu", [=](const arfluid::sim::SolverSetup& setup) {
        auto backend = std::make_unique<CudaBackend>(setup, options);
        backend->use_close_lists(lists);
        return backend;
      });
      run_steps(gpu, 40);
      if (lists) state = const_cast<CudaBackend&>(dynamic_cast<const CudaBackend&>(gpu.backend())).list_state();
      return by_id(gpu);
    };
    const ById a = run(true), b = run(false);
    ASSERT_EQ(a.x.size(), b.x.size());
    std::printf("%s: %u stale pair passes, %.1f %% of their particles searched the grid\n", name.c_str(),
                state.grid_passes, 100.0 * state.grid_particles / std::max(1.0, 1.0 * state.grid_passes * a.x.size()));
    EXPECT_GT(state.grid_passes, 0u) << "no pass found the lists stale: the movers' path is not exercised";
    EXPECT_LT(state.grid_particles, uint64_t{state.grid_passes} * a.x.size() / 2)
        << "in the stale passes most particles searched the grid";
    expect_same_bits(a, b, name, false);
  }
}

// The wide kernels (CudaOptions::wide_particles, clavet2005.cu) run the same
// bodies with fewer registers and fewer list slots staged in shared memory,
// so they give the same bits; here on a scene far below the count that
// picks them by default, where lists overflow the 32 staged slots.
TEST(CudaSim, WideKernelsGiveTheSameBits) {
  REQUIRE_GPU();
  for (int cells_per_h : {1, 2}) {
    auto run = [=](int wide_particles) {
      Simulation gpu(dam_break_with_turning_box(), "gpu", [=](const arfluid::sim::SolverSetup& setup) {
        arfluid::cuda::sim::CudaOptions options;
        options.cells_per_h = cells_per_h;
        options.x_splits = 1;  // the same grid for both (the default splits wide scenes' cells)
        options.wide_particles = wide_particles;
        return std::make_unique<arfluid::cuda::sim::CudaBackend>(setup, options);
      });
      run_steps(gpu, 40);
      return by_id(gpu);
    };
    const ById a = run(arfluid::cuda::sim::CudaOptions{}.wide_particles), b = run(0);
    ASSERT_GT(arfluid::cuda::sim::CudaOptions{}.wide_particles, static_cast<int>(a.x.size()));
    ASSERT_EQ(a.x.size(), b.x.size());
    const std::string layout = "cells of h/" + std::to_string(cells_per_h);
    expect_same_bits(a, b, layout, true);
  }
}

namespace {

// 40 steps of the dam break whose box turns through the liquid (contacts
// and movers), on a CUDA backend of `options`: the state, the contacts over
// the steps and the last step's top speed.
struct DrivenRun {
  ById state;
  uint64_t contacts = 0;
  float max_speed = 0;
};
DrivenRun run_driven(const arfluid::cuda::sim::CudaOptions& options, const std::string& what) {
  Simulation gpu(dam_break_with_turning_box(), "gpu", [=](const arfluid::sim::SolverSetup& setup) {
    return std::make_unique<arfluid::cuda::sim::CudaBackend>(setup, options);
  });
  DrivenRun out;
  for (int k = 0; k < 40; ++k) {
    gpu.drive_solids_by_path();
    EXPECT_TRUE(gpu.step()) << "NaN at step " << k + 1 << ", " << what;
    out.contacts += gpu.last_step().contacts;
    out.max_speed = gpu.last_step().max_speed;
  }
  out.state = by_id(gpu);
  return out;
}

// Two driven runs give the same bits and the same step totals, and the
// contacts were exercised.
void expect_same_driven_runs(const DrivenRun& a, const DrivenRun& b, const std::string& what, bool densities) {
  ASSERT_GT(arfluid::cuda::sim::CudaOptions{}.wide_particles, static_cast<int>(a.state.x.size()));
  ASSERT_EQ(a.state.x.size(), b.state.x.size());
  EXPECT_GT(a.contacts, 0u) << "no particle met the box or a wall: the contacts are not exercised";
  EXPECT_EQ(a.contacts, b.contacts) << what;
  EXPECT_EQ(a.max_speed, b.max_speed) << what;
  expect_same_bits(a.state, b.state, what, densities);
}

// The kernels of scenes below and above CudaOptions::wide_particles.
const char* kernels_of(int wide_particles) { return wide_particles == 0 ? "wide kernels" : "kernels without bounds"; }

}  // namespace

// The last relaxation pass with the velocities and contacts in one kernel
// (CudaOptions::fused_contacts) gives the bits of the two kernels, on a
// scene whose turning box the particles meet, on both kernel builds; and the
// step's totals (contacts, top speed) are the same.
TEST(CudaSim, FusedLastPassGivesTheBitsOfTwoPasses) {
  REQUIRE_GPU();
  for (int wide_particles : {arfluid::cuda::sim::CudaOptions{}.wide_particles, 0}) {
    auto run = [=](bool fused) {
      arfluid::cuda::sim::CudaOptions options;
      options.wide_particles = wide_particles;
      options.fused_contacts = fused;
      return run_driven(options, fused ? "fused" : "two kernels");
    };
    expect_same_driven_runs(run(true), run(false), kernels_of(wide_particles), false);
  }
}

// The one-thread kernels launched to overlap the pass before them
// (CudaOptions::programmatic_launch, cuda/launch.cuh) give the bits of
// ordinary launches: none reads the totals before that pass has finished.
// One that did would race, and on a scene this small it is scheduled while
// the pass still runs.
TEST(CudaSim, ProgrammaticLaunchGivesTheSameBits) {
  REQUIRE_GPU();
  if (!arfluid::cuda::sim::programmatic_launch_available()) {
    GTEST_SKIP() << "programmatic launches need a GPU and kernels of compute capability 9.0 or later: both runs "
                    "would launch the ordinary way";
  }
  for (int wide_particles : {arfluid::cuda::sim::CudaOptions{}.wide_particles, 0}) {
    auto run = [=](bool programmatic) {
      arfluid::cuda::sim::CudaOptions options;
      options.wide_particles = wide_particles;
      options.programmatic_launch = programmatic;
      return run_driven(options, programmatic ? "programmatic launches" : "ordinary launches");
    };
    expect_same_driven_runs(run(true), run(false), kernels_of(wide_particles), true);
  }
}

// --backend: auto takes the GPU where there is one; without, auto says why
// and takes the CPU, and cuda is refused naming the option.
TEST(CudaSim, BackendChoiceFollowsTheDevice) {
  const std::string why = arfluid::cuda::why_no_gpu();
  const BackendPick automatic = pick_backend("auto", tank());
  EXPECT_EQ(pick_backend("cpu", tank()).name, "cpu");
  if (why.empty()) {
    EXPECT_EQ(automatic.name, "cuda");
    EXPECT_EQ(pick_backend("cuda", tank()).name, "cuda");
    SceneDesc springs = tank();
    springs.fluid.springs = true;
    EXPECT_EQ(pick_backend("auto", springs).name, "cpu");
    EXPECT_NE(pick_backend("auto", springs).note.find("springs"), std::string::npos);
  } else {
    std::printf("NO GPU: %s — auto picks the CPU\n", why.c_str());
    EXPECT_EQ(automatic.name, "cpu");
    EXPECT_NE(automatic.note.find("no CUDA device"), std::string::npos) << automatic.note;
    try {
      pick_backend("cuda", tank());
      ADD_FAILURE() << "--backend cuda without a device should be refused";
    } catch (const arfluid::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--backend cuda: no CUDA device"), std::string::npos) << e.what();
    }
  }
}
