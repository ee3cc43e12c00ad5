// The mesh stage: particles in, the liquid's surface out, after every sim step.
//
// colour field c_s on a sparse lattice (colour_field.hpp, seed eq. 7)
//   -> marching cubes at c_s = T (marching_cubes.hpp)
//   -> optional speck removal (mesh_components.hpp)
//   -> optional Taubin smoothing (taubin_smoothing.hpp).
// Every parameter defaults from the particle spacing s. A SurfaceMesher keeps
// all its buffers between builds, so steady-state meshing allocates nothing
// once the liquid stops growing. One mesher per thread; build() is not reentrant.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "mesh/brick_field.hpp"
#include "mesh/colour_field.hpp"
#include "mesh/marching_cubes.hpp"
#include "mesh/mesh.hpp"
#include "mesh/mesh_components.hpp"
#include "mesh/taubin_smoothing.hpp"

namespace arfluid::mesh {

struct SurfaceParams {
  float particle_spacing = 0;     // s (m), the sim's lattice spacing; required
  float cell_size = 0;            // lattice node spacing (m); 0: s / 2
  float kernel_radius = 0;        // h of W_cs (m); 0: 2 s
  float iso_threshold = 0.5f;     // T: surface at c_s = T (c_s ~ 1 inside, 0 outside)
  int taubin_steps = 0;           // lambda/mu pairs after marching; 0: off
  float taubin_lambda = 0.5f;
  float taubin_mu = -0.53f;
  size_t min_component_triangles = 0;  // drop components smaller than this; 0: off

  // With the zero defaults filled in; throws std::invalid_argument naming the bad field.
  SurfaceParams resolved() const;
};

class SurfaceMesher {
 public:
  explicit SurfaceMesher(const SurfaceParams& params);

  // Meshes the surface of `positions` into `out` (geometry replaced, buffers
  // reused). Non-finite positions are skipped. `out.frame_id` and `out.t_ns`
  // are left for the caller, or set by the overload below.
  void build(std::span<const Eigen::Vector3f> positions, Mesh& out);
  void build(std::span<const Eigen::Vector3f> positions, FrameId frame_id, int64_t t_ns, Mesh& out);

  const SurfaceParams& params() const noexcept { return params_; }

  // What the last build touched: the narrow band's size, for benchmarks.
  struct Stats {
    size_t particles = 0;
    int field_bricks = 0;    // bricks where c_s was evaluated (512 nodes each)
    int surface_bricks = 0;  // bricks marched
    int64_t box_nodes = 0;   // nodes a dense lattice over the same box would have
  };
  const Stats& last_stats() const noexcept { return stats_; }

 private:
  SurfaceParams params_;
  ColourFieldBuilder colour_;
  BrickField field_;
  MarchingCubes marching_;
  MeshComponents components_;
  TaubinSmoothing taubin_;
  std::vector<Eigen::Vector3f> finite_;
  Stats stats_;
};

}  // namespace arfluid::mesh
