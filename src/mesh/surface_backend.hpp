// The `--backend cpu|cuda|auto` of the commands that mesh (`arfluid mesh`,
// `sim --mesh`, `bench mesh`, `run`): which hardware builds the liquid's
// surface. Both backends make the same mesh (the GPU's is the CPU's vertex for
// vertex, up to the rounding of the colour field's sums: cuda/mesh/README.md).
//
//   cpu   SurfaceMesher (surface_mesher.hpp), OpenMP.
//   cuda  CudaSurfaceMesher (cuda/mesh/surface_mesher.hpp); an InputError
//         naming "--backend cuda" when this build has none or there is no
//         usable device. Given a Simulation on the CUDA solver backend it
//         meshes the particles where they are, on the device (no copy back).
//   auto  CUDA when it is built and a device is present, else the CPU.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mesh/mesh.hpp"
#include "mesh/surface_mesher.hpp"
#include "sim/simulation.hpp"

namespace arfluid::mesh {

class SurfaceBackend {
 public:
  virtual ~SurfaceBackend() = default;

  virtual const char* name() const = 0;  // "cpu", "cuda"
  virtual std::string describe() const = 0;
  virtual const SurfaceParams& params() const = 0;  // resolved
  virtual const SurfaceMesher::Stats& last_stats() const = 0;

  // The surface of `positions` (non-finite ones skipped) into `out`, geometry
  // replaced; `out.frame_id` and `out.t_ns` are left as they are.
  virtual void build(std::span<const Eigen::Vector3f> positions, Mesh& out) = 0;
  // The surface of the simulation's particles as they are after its last step.
  virtual void build(const sim::Simulation& simulation, Mesh& out) { build(simulation.positions(), out); }

  // A copy of the simulation's particles as they are now (the CUDA backend
  // copies a CUDA simulation's on the device), for build_kept(), which may then
  // run on another thread while the simulation steps on: the mesh a step
  // behind. keep() and build_kept() are not to overlap each other.
  virtual void keep(const sim::Simulation& simulation) {
    const std::span<const Eigen::Vector3f> x = simulation.positions();
    kept_.assign(x.begin(), x.end());
  }
  virtual void build_kept(Mesh& out) { build(kept_, out); }

 private:
  std::vector<Eigen::Vector3f> kept_;
};

// Makes a backend for resolved-or-not params; throws std::invalid_argument
// naming a bad field (SurfaceParams::resolved).
using SurfaceBackendFactory = std::function<std::unique_ptr<SurfaceBackend>(const SurfaceParams&)>;

struct SurfaceBackendPick {
  SurfaceBackendFactory factory;
  std::string name;  // "cpu" or "cuda"
  std::string note;  // for auto that chose the CPU in a CUDA build: why (print it once)
};

// `option` is cpu, cuda or auto (anything else: InputError naming --backend).
SurfaceBackendPick pick_surface_backend(const std::string& option);

std::unique_ptr<SurfaceBackend> make_cpu_surface_backend(const SurfaceParams& params);

}  // namespace arfluid::mesh
