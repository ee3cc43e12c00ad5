// Picking the surface backend for --backend (see surface_backend.hpp).
#include <utility>

#include "mesh/surface_backend.hpp"
#include "runtime/errors.hpp"

#if ARFLUID_HAVE_CUDA
#include "cuda/device_info.hpp"
#include "cuda/mesh/cuda_surface_backend.hpp"
#endif

namespace arfluid::mesh {

namespace {

class CpuSurfaceBackend final : public SurfaceBackend {
 public:
  explicit CpuSurfaceBackend(const SurfaceParams& params) : mesher_(params) {}
  const char* name() const override { return "cpu"; }
  std::string describe() const override { return "cpu mesh: SurfaceMesher (OpenMP)"; }
  const SurfaceParams& params() const override { return mesher_.params(); }
  const SurfaceMesher::Stats& last_stats() const override { return mesher_.last_stats(); }
  void build(std::span<const Eigen::Vector3f> positions, Mesh& out) override { mesher_.build(positions, out); }
  using SurfaceBackend::build;

 private:
  SurfaceMesher mesher_;
};

SurfaceBackendPick cpu(std::string note = {}) { return {make_cpu_surface_backend, "cpu", std::move(note)}; }

}  // namespace

std::unique_ptr<SurfaceBackend> make_cpu_surface_backend(const SurfaceParams& params) {
  return std::make_unique<CpuSurfaceBackend>(params);
}

SurfaceBackendPick pick_surface_backend(const std::string& option) {
  if (option != "cpu" && option != "cuda" && option != "auto") {
    throw InputError("--backend", "must be cpu, cuda or auto, got '" + option + "'");
  }
  if (option == "cpu") return cpu();
#if ARFLUID_HAVE_CUDA
  const cuda::Devices devices = cuda::cuda_devices();
  if (!devices.devices.empty()) return {cuda::mesh::make_cuda_surface_backend, "cuda", ""};
  const std::string why = "no CUDA device (" + devices.why_none + ")";
  if (option == "cuda") throw InputError("--backend cuda", why);
  return cpu("--backend auto: " + why + "; meshing on the CPU");
#else
  if (option == "cuda") throw InputError("--backend cuda", "no CUDA backend in this build");
  return cpu();
#endif
}

}  // namespace arfluid::mesh
