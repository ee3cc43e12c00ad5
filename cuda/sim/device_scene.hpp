// What the CUDA sim kernels are given, as plain structs (no Eigen): the
// particle arrays on the device, the grid, the boundaries and the liquid's
// parameters. Shared by the host side (cuda_backend.cpp, compiled by the C++
// compiler) and the kernels (*.cu), so both agree on one layout.
//
// Particles are kept sorted by grid cell, re-sorted at the predicted
// positions in every substep (neighbour_grid.cu); positions and velocities are float4 records
// (x, y, z, 0) so a neighbour is one 16-byte load.
#pragma once

#include <cstdint>

#include <vector_types.h>

namespace arfluid::cuda::sim {

// Solids a kernel can see at once; a scene with more runs on the CPU.
inline constexpr int kMaxSolids = 16;

// The close lists' slots per particle (cuda/sim/close_lists.cuh).
inline constexpr uint32_t kCloseSlots = 96;

// A rigid solid as sim::Solid (solid.hpp): shape in its own frame, pose, motion.
struct DeviceSolid {
  int type = 0;  // sim::SolidType: 0 sphere, 1 box, 2 capsule
  float radius = 0;
  float half_extents[3] = {0, 0, 0};
  float half_length = 0;
  float bounding_radius = 0;
  float R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // R_world_solid, row-major
  float t[3] = {0, 0, 0};                    // t_world_solid
  float linear_velocity[3] = {0, 0, 0};
  float angular_velocity[3] = {0, 0, 0};
  float adhesion = 0;  // 1 + cos θ of its contact angle (sim::Solid::adhesion)
};

// The container and the solids, with the Harada 2007 wall-weight tables
// (wall_weight.hpp: float4 = density, near density, push, near push).
struct DeviceBoundaries {
  float lo[3], hi[3];  // container
  int solid_count = 0;
  DeviceSolid solids[kMaxSolids];
  const float4* wall_table = nullptr;  // `wall_samples` over d in [0, h]
  int wall_samples = 0;
  const float4* edge_table = nullptr;  // edge_samples² over [0, h]², index a * edge_samples + b
  int edge_samples = 0;
};

// The uniform grid: cell c of the sorted particles is [cell_start[c], cell_start[c + 1]).
// marks: one stamp a cell, where the lists may miss a neighbour of a particle
// in that cell (close_lists.cuh, "movers").
// Cells are cubes of side 1/inv_cell_size, or split along x into
// inv_cell_x/inv_cell_size slabs (CudaOptions::x_splits).
struct DeviceGrid {
  float origin[3];
  float inv_cell_size;  // y and z (and x unless split)
  float inv_cell_x;     // x
  int dims[3];
  const uint32_t* cell_start = nullptr;  // dims product + 1 entries
  uint32_t* marks = nullptr;             // dims product entries
};

struct DeviceParams {
  float h, inv_h, inv_h2;  // inv_h2 = 1/h², the density passes' (clavet2005.cu, density_weight)
  float pressure_density, stiffness, near_stiffness;  // P = k (ρ − pressure_density), SimParameters'
  float viscosity_linear, viscosity_quadratic;
  float friction, restitution, max_speed;
  float spacing;
  float gravity[3];
  // Surface tension and adhesion (src/sim/surface_tension.hpp), SimParameters':
  // the CSF coefficient (0: off), the adhesion's pull, the container's 1 + cos θ,
  // and the curvature's floor of support (1.5 s²) and bound (1/h).
  float csf_force, adhesion_acceleration, container_adhesion;
  float min_curvature_support, max_curvature;
  int close_lists;  // 0: every pass searches the grid (CudaBackend::use_close_lists)
  float list_margin;         // the close lists' margin m (a length, CudaOptions::list_margin h)
  int wide_particles;        // from this many particles on, the pair passes run their wide kernels (CudaOptions)
  int programmatic_launch;   // 1: the one-thread kernels are launched to overlap the pass before (CudaOptions)
};

// Whether a scene of n particles is wide: it runs the pair passes' wide
// kernels (clavet2005.cu) and, unless told otherwise, cells of h (CudaOptions).
inline bool wide_scene(int n, const DeviceParams& c) { return n >= c.wide_particles; }

// Reductions of a substep or step, integer atomics only (maxima of
// non-negative floats as their bit patterns), so they are the same every run.
// The close lists and the grid are made at the same positions, x_list (the
// predicted positions after the sort), and kept until the next substep's
// prediction has read them (close_lists.cuh); the drifts measure the motion
// from there.
struct DeviceTotals {
  unsigned long long contacts;
  unsigned long long penetrations;
  uint32_t first_bad_id;  // lowest id gone non-finite (0xffffffff: none)
  uint32_t speed2_bits;   // max |v|² at the end of the last substep
  uint32_t drift2_bits;   // max |x − x_list|² of the positions the next pair pass reads
  uint32_t relaxed_drift2_bits;  // max |x_relaxed − x_list|² of the last relaxation pass
  float list_margin;             // the margin m the lists were made with: they hold while 2√drift2 ≤ m
  uint32_t grid_passes;          // pair passes that found the lists stale and searched the grid (since the start)
  uint32_t marks_stamp;          // the stamp of the marked cells (close_lists.cuh) the next pair pass reads
  unsigned long long grid_particles;  // particles of such passes that searched the grid (since the start)
};

// The particle arrays (device pointers), in sorted order (but v, x and id
// between a substep's sort and its velocities pass: neighbour_grid.hpp).
struct DeviceParticles {
  int n = 0;
  float4* x = nullptr;     // positions at the substep's start; the contacts pass writes the next into x_next
  float4* v = nullptr;     // velocities at the substep's start (read before its sort); the contacts pass writes the next
  float4* x_pred = nullptr;   // predicted positions (viscosity + prediction)
  float4* x_relaxed = nullptr;  // after the relaxation displacement
  uint32_t* id = nullptr;  // each particle's id; the contacts pass writes them again, sorted, into id_next
  float* density = nullptr;
  // (P, P_near) of the density pass: one 8-byte read per neighbour in the relaxation.
  float2* pressures = nullptr;
  // Surface tension only: the unit colour gradient n̂ and the surface weight ω
  // (x, y, z, w), and |G| (surface_tension.hpp), from the density pass.
  float4* normal = nullptr;
  float* surface_gradient = nullptr;
  // The close lists (close_lists.cuh): kCloseSlots × n indices, slot-major;
  // each particle's count (kNoList: overflowed); the positions they were made at.
  uint32_t* close = nullptr;
  uint32_t* close_count = nullptr;
  float4* x_list = nullptr;
  // From a substep's sort to its velocities pass, x and id keep the order
  // they had before the sort: particle i's are x[from[i]] and id[from[i]],
  // and the velocities pass writes them, sorted, into x_next and id_next,
  // which then trade places with x and id (neighbour_grid.hpp). Null outside
  // that stretch.
  const uint32_t* from = nullptr;
  float4* x_next = nullptr;
  uint32_t* id_next = nullptr;
};

}  // namespace arfluid::cuda::sim
