// The CUDA surface backend (see cuda_surface_backend.hpp).
#include "cuda/mesh/cuda_surface_backend.hpp"

#include <string>

#include "cuda/cuda_check.hpp"
#include "cuda/device_array.hpp"
#include "cuda/mesh/surface_mesher.hpp"
#include "cuda/sim/cuda_backend.hpp"

namespace arfluid::cuda::mesh {

namespace {

namespace host = arfluid::mesh;

class CudaSurfaceBackend final : public host::SurfaceBackend {
 public:
  explicit CudaSurfaceBackend(const host::SurfaceParams& params) : mesher_(params) {}
  const char* name() const override { return "cuda"; }
  std::string describe() const override { return mesher_.describe(); }
  const host::SurfaceParams& params() const override { return mesher_.params(); }
  const host::SurfaceMesher::Stats& last_stats() const override { return mesher_.last_stats(); }
  void build(std::span<const Eigen::Vector3f> positions, host::Mesh& out) override { mesher_.build(positions, out); }
  void build(const arfluid::sim::Simulation& simulation, host::Mesh& out) override {
    const auto* gpu = dynamic_cast<const arfluid::cuda::sim::CudaBackend*>(&simulation.backend());
    if (gpu == nullptr) {
      mesher_.build(simulation.positions(), out);
      return;
    }
    mesher_.build_device(gpu->device_positions(), static_cast<int>(simulation.particle_count()), out);
  }

  void keep(const arfluid::sim::Simulation& simulation) override {
    const auto* gpu = dynamic_cast<const arfluid::cuda::sim::CudaBackend*>(&simulation.backend());
    kept_on_device_ = gpu != nullptr;
    if (!kept_on_device_) {
      host::SurfaceBackend::keep(simulation);
      return;
    }
    // Device to device on the mesher's stream, waited for: the simulation's next
    // step may overwrite its positions as soon as this returns.
    kept_count_ = static_cast<int>(simulation.particle_count());
    float4* copy = kept_.fit(static_cast<size_t>(kept_count_));
    ARFLUID_CUDA_CHECK(cudaMemcpyAsync(copy, gpu->device_positions(), static_cast<size_t>(kept_count_) * sizeof(float4),
                                       cudaMemcpyDeviceToDevice, mesher_.stream()));
    ARFLUID_CUDA_CHECK(cudaStreamSynchronize(mesher_.stream()));
  }
  void build_kept(host::Mesh& out) override {
    if (!kept_on_device_) {
      host::SurfaceBackend::build_kept(out);
      return;
    }
    mesher_.build_device(kept_.data(), kept_count_, out);
  }

 private:
  CudaSurfaceMesher mesher_;
  DeviceArray<float4> kept_;
  int kept_count_ = 0;
  bool kept_on_device_ = false;
};

}  // namespace

std::unique_ptr<host::SurfaceBackend> make_cuda_surface_backend(const host::SurfaceParams& params) {
  return std::make_unique<CudaSurfaceBackend>(params);
}

}  // namespace arfluid::cuda::mesh
