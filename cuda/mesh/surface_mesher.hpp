// The mesh stage on the GPU: the twin of mesh::SurfaceMesher
// (src/mesh/surface_mesher.hpp), with the same SurfaceParams and the same Mesh out.
//
// particles (host, or already on the device) -> box -> particle grid (CUB sort)
//   -> bricks within h (marked, scanned) -> colour field per brick (colour_field.cu)
//   -> surface bricks (scanned) -> pass 1: edges numbered, cases -> scans
//   -> pass 2: vertices, normals, triangles, their box (marching_cubes.cu)
//   -> the Mesh's arrays (pinned by this mesher) -> [speck removal] [Taubin smoothing]
// The mesh is the CPU's, vertex for vertex, up to the rounding of the field's
// sums. Speck removal and Taubin smoothing (both off by default) run on the
// host, the CPU's own code, on the downloaded mesh. The host waits five times
// a build: for the box, the stored bricks, the surface bricks and the mesh's
// size (to size the buffers, which grow geometrically and are kept between
// builds), and for the mesh itself, copied once, from the device straight into
// the Mesh's arrays, with its bounds (reduced on the device) and fault flag.
// Those arrays are allocated pinned (src/mesh/mesh_memory.hpp) when they must
// grow, and kept by whoever holds the Mesh: reuse a Mesh between builds.
// Every CUDA call is checked (cuda_check.hpp); a lattice past
// BrickField::kMaxBricks is refused with the CPU's std::length_error.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include <Eigen/Core>
#include <cuda_runtime_api.h>

#include "cuda/device_array.hpp"
#include "cuda/mesh/colour_field.hpp"
#include "cuda/mesh/device_lattice.hpp"
#include "cuda/mesh/marching_cubes.hpp"
#include "mesh/mesh.hpp"
#include "mesh/mesh_components.hpp"
#include "mesh/surface_mesher.hpp"
#include "mesh/taubin_smoothing.hpp"

namespace arfluid::cuda::mesh {

class CudaSurfaceMesher {
 public:
  // Throws CudaError when there is no usable device.
  explicit CudaSurfaceMesher(const arfluid::mesh::SurfaceParams& params);
  ~CudaSurfaceMesher();
  CudaSurfaceMesher(const CudaSurfaceMesher&) = delete;
  CudaSurfaceMesher& operator=(const CudaSurfaceMesher&) = delete;

  // Host particles (non-finite ones skipped), uploaded through pinned memory.
  void build(std::span<const Eigen::Vector3f> positions, arfluid::mesh::Mesh& out);
  // Particles already on the device (x, y, z of n float4 records, e.g. the CUDA
  // sim backend's), written before the call (that backend has waited) or by
  // work enqueued earlier on stream().
  void build_device(const float4* x, int n, arfluid::mesh::Mesh& out);

  const arfluid::mesh::SurfaceParams& params() const noexcept { return params_; }
  const arfluid::mesh::SurfaceMesher::Stats& last_stats() const noexcept { return stats_; }
  cudaStream_t stream() const noexcept { return stream_; }

  // Where the last build's time went, host clock between the build's waits for
  // the device (ms): the box (and an upload), the grid and the stored bricks,
  // the colour field and the surface bricks, the mesh's size, the mesh, its
  // bounds and its copy into the Mesh (the arrays sized there too), and the
  // host's own part after the last wait (specks, smoothing: off by default).
  struct Phases {
    double box = 0, bricks = 0, field = 0, size = 0, mesh = 0, host = 0;
    // Only with time_kernels(true), else 0: device time (CUDA events) of the
    // colour field's gather kernel (part of field), of pass 2 (part of mesh),
    // and of the mesh's download after it (part of mesh).
    double gather = 0, pass2 = 0, download = 0;
  };
  const Phases& last_phases() const noexcept { return phases_; }
  // Records CUDA events around the gather, pass 2 and the download (a few
  // microseconds a build, so off unless a benchmark asks).
  void time_kernels(bool on) noexcept { time_kernels_ = on; }
  std::string describe() const;

 private:
  template <class T>
  T read_back(const T* device_value);  // waits for the stream
  void mark(int event);                 // records events_[event] when timing kernels
  double between(int from, int to) const;

  arfluid::mesh::SurfaceParams params_;
  cudaStream_t stream_ = nullptr;
  arfluid::mesh::SurfaceMesher::Stats stats_;
  Phases phases_;
  bool time_kernels_ = false;
  cudaEvent_t events_[5] = {};  // gather begin, end; pass 2 begin, end; download end
  arfluid::mesh::MeshComponents components_;
  arfluid::mesh::TaubinSmoothing taubin_;

  PinnedArray<float4> upload_;
  DeviceArray<float4> x_;
  DeviceArray<Box> box_partial_, box_;
  DeviceArray<uint32_t> keys_, keys_sorted_, order_, order_sorted_, cell_start_;
  DeviceArray<float4> sorted_;
  DeviceArray<unsigned char> temp_;
  DeviceArray<int32_t> flags_, scan_, slot_of_brick_, active_brick_, count_;
  DeviceArray<float> values_, range_;
  DeviceArray<int32_t> surface_of_padded_, padded_brick_;
  DeviceArray<int16_t> edge_vertex_;
  DeviceArray<uint8_t> cube_case_;
  DeviceArray<uint2> brick_counts_, offset_;  // per surface brick: vertices and triangles, their scan
  DeviceArray<float> positions_, normals_;
  DeviceArray<uint32_t> indices_;
  DeviceArray<MeshTail> tail_;
  PinnedArray<uint32_t> counts_host_;
};

}  // namespace arfluid::cuda::mesh
