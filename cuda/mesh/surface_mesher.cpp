// The mesh stage on the GPU (see surface_mesher.hpp).
#include "cuda/mesh/surface_mesher.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <vector_functions.h>

#include "cuda/cuda_check.hpp"
#include "cuda/mesh/lattice_layout.hpp"
#include "cuda/mesh/marching_cubes.hpp"
#include "mesh/colour_field.hpp"

namespace arfluid::cuda::mesh {

namespace host = arfluid::mesh;

namespace {

using Clock = std::chrono::steady_clock;

// Milliseconds from `t` to now; `t` moves to now.
double lap(Clock::time_point& t) {
  const Clock::time_point now = Clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - t).count();
  t = now;
  return ms;
}

// The Mesh's arrays, when this mesher sizes them: page-locked, so the mesh's
// download runs at full speed straight into the memory its users read (see
// src/mesh/mesh_memory.hpp for why not staging buffers, nor registering the
// vectors' memory). Allocated only when an array must grow (1.5x), freed by
// the array's last owner, wherever that is; cudaFreeHost waits for the device.
void* pinned_allocate(size_t bytes) {
  void* p = nullptr;
  ARFLUID_CUDA_CHECK(cudaMallocHost(&p, bytes));
  return p;
}
void pinned_release(void* p) noexcept { cudaFreeHost(p); }  // teardown or regrowth: nothing to report to
constexpr host::HostMemory kPinnedMemory{&pinned_allocate, &pinned_release};

}  // namespace

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "the mesh's vertices are copied as packed float triples");
static_assert(kBrick == arfluid::mesh::BrickField::kBrick, "the GPU's bricks are the CPU's");

CudaSurfaceMesher::CudaSurfaceMesher(const host::SurfaceParams& params) : params_(params.resolved()) {
  ARFLUID_CUDA_CHECK(cudaSetDevice(0));
  ARFLUID_CUDA_CHECK(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking));
  upload_marching_cubes_tables();
  box_partial_.fit(kBoxBlocks);
  box_.fit(1);
  count_.fit(2);
  tail_.fit(1);
  counts_host_.fit(16);
  for (cudaEvent_t& e : events_) ARFLUID_CUDA_CHECK(cudaEventCreate(&e));
}

CudaSurfaceMesher::~CudaSurfaceMesher() {
  if (stream_) {
    cudaStreamSynchronize(stream_);
    cudaStreamDestroy(stream_);
  }
  for (cudaEvent_t e : events_) {
    if (e) cudaEventDestroy(e);
  }
}

void CudaSurfaceMesher::mark(int event) {
  if (time_kernels_) ARFLUID_CUDA_CHECK(cudaEventRecord(events_[event], stream_));
}

double CudaSurfaceMesher::between(int from, int to) const {
  float ms = 0;
  ARFLUID_CUDA_CHECK(cudaEventElapsedTime(&ms, events_[from], events_[to]));
  return ms;
}

std::string CudaSurfaceMesher::describe() const {
  int device = 0;
  ARFLUID_CUDA_CHECK(cudaGetDevice(&device));
  cudaDeviceProp prop{};
  ARFLUID_CUDA_CHECK(cudaGetDeviceProperties(&prop, device));
  return std::string("cuda mesh: ") + prop.name;
}

template <class T>
T CudaSurfaceMesher::read_back(const T* device_value) {
  static_assert(sizeof(T) <= 16 * sizeof(uint32_t));
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(counts_host_.data(), device_value, sizeof(T), cudaMemcpyDeviceToHost, stream_));
  ARFLUID_CUDA_CHECK(cudaStreamSynchronize(stream_));
  T value;
  std::memcpy(&value, counts_host_.data(), sizeof(T));
  return value;
}

void CudaSurfaceMesher::build(std::span<const Eigen::Vector3f> positions, host::Mesh& out) {
  if (positions.empty()) {
    host::clear_geometry(out);
    stats_ = {};
    return;
  }
  const int n = static_cast<int>(positions.size());
  float4* staged = upload_.fit(positions.size());
  for (int i = 0; i < n; ++i) staged[i] = make_float4(positions[i].x(), positions[i].y(), positions[i].z(), 0.0f);
  x_.fit(positions.size());
  ARFLUID_CUDA_CHECK(cudaMemcpyAsync(x_.data(), staged, positions.size() * sizeof(float4), cudaMemcpyHostToDevice, stream_));
  build_device(x_.data(), n, out);
}

void CudaSurfaceMesher::build_device(const float4* x, int n, host::Mesh& out) {
  host::clear_geometry(out);
  stats_ = {};
  phases_ = {};
  if (n == 0) return;
  Clock::time_point t = Clock::now();

  // The particles' box (finite ones): the lattice and the grid are laid over it.
  particle_box(x, n, box_partial_.data(), box_.data(), stream_);
  const Box box = read_back(box_.data());
  phases_.box = lap(t);
  stats_.particles = box.finite;
  if (box.finite == 0) return;
  const float h = params_.kernel_radius, cell = params_.cell_size, s = params_.particle_spacing;

  // The lattice and the particle grid, laid as the CPU lays them (lattice_layout.hpp).
  BrickLattice f = lay_lattice(box, cell, h);
  const int64_t bricks = f.bricks;
  ParticleGrid g = lay_grid(box, h);
  SortBuffers sort;
  sort.key_bits = 1;
  while ((int64_t{1} << sort.key_bits) <= g.cells) ++sort.key_bits;  // keys run to g.cells (non-finite)
  sort.keys = keys_.fit(n);
  sort.keys_sorted = keys_sorted_.fit(n);
  sort.order = order_.fit(n);
  sort.order_sorted = order_sorted_.fit(n);
  sort.cell_start = cell_start_.fit(static_cast<size_t>(g.cells) + 1);
  sort.sorted = sorted_.fit(n);
  // One CUB scratch for the sort and both scans before the next wait (a buffer
  // regrown while kernels still read it would be freed under them).
  const long long padded = padded_bricks(f);
  const size_t brick_scan_bytes = scan_temp_bytes(f.bricks);
  const size_t padded_scan_bytes = scan_temp_bytes(static_cast<int>(padded));
  sort.temp_bytes = sort_temp_bytes(n, sort.key_bits);
  sort.temp = temp_.fit(std::max({sort.temp_bytes, brick_scan_bytes, padded_scan_bytes}));
  g.cell_start = sort.cell_start;
  g.sorted = sort.sorted;
  sort_particles(x, n, g, sort, stream_);

  // Stored bricks and the colour field on them.
  int32_t* flags = flags_.fit(bricks);
  int32_t* scan = scan_.fit(bricks);
  f.slot_of_brick = slot_of_brick_.fit(bricks);
  f.active_brick = active_brick_.fit(bricks);
  mark_bricks(g, static_cast<int>(box.finite), h, f, flags, stream_);
  number_bricks(f, flags, scan, temp_.data(), brick_scan_bytes, slot_of_brick_.data(),
                active_brick_.data(), count_.data(), stream_);
  f.active = read_back(count_.data());
  phases_.bricks = lap(t);
  f.values = values_.fit(static_cast<size_t>(f.active) * kBrickNodes);
  f.range = range_.fit(2 * static_cast<size_t>(f.active));
  mark(0);
  gather_colour_field(g, h, s * s * s * host::colour_kernel(0.0f, h), f, values_.data(), range_.data(), stream_);
  mark(1);

  // Marching cubes: surface bricks, pass 1, the mesh's size, pass 2.
  const float iso = params_.iso_threshold;
  flags = flags_.fit(padded);
  scan = scan_.fit(padded);
  SurfaceBricks sb;
  sb.surface_of_padded = surface_of_padded_.fit(padded);
  sb.padded_brick = padded_brick_.fit(padded);
  find_surface_bricks(f, iso, flags, scan, temp_.data(), padded_scan_bytes, surface_of_padded_.data(),
                      padded_brick_.data(), count_.data() + 1, stream_);
  sb.count = read_back(count_.data() + 1);
  phases_.field = lap(t);
  const size_t m = static_cast<size_t>(sb.count);
  sb.edge_vertex = edge_vertex_.fit(m * kEdgesPerBrick);
  sb.cube_case = cube_case_.fit(m * kBrickNodes);
  sb.offset = offset_.fit(m + 1);
  const size_t offset_bytes = offset_scan_temp_bytes(sb.count + 1);
  number_edges(f, iso, sb, edge_vertex_.data(), cube_case_.data(), brick_counts_.fit(m + 1), offset_.data(),
               temp_.fit(offset_bytes), offset_bytes, stream_);
  const uint2 totals = read_back(offset_.data() + m);
  const size_t vertices = totals.x, triangles = totals.y;
  phases_.size = lap(t);
  float* positions = positions_.fit(3 * vertices);
  float* normals = normals_.fit(3 * vertices);
  uint32_t* indices = indices_.fit(3 * triangles);
  mark(2);
  write_mesh(f, iso, sb, positions, normals, indices, tail_.data(), stream_);
  mark(3);

  // Straight into the Mesh's arrays, pinned by the mesher (kPinnedMemory), and the tail.
  host::fit_from(out.positions, vertices, kPinnedMemory);
  host::fit_from(out.normals, vertices, kPinnedMemory);
  host::fit_from(out.indices, 3 * triangles, kPinnedMemory);
  MeshTail tail;
  try {
    if (vertices > 0) {
      ARFLUID_CUDA_CHECK(cudaMemcpyAsync(static_cast<void*>(out.positions.data()), positions,
                                         3 * vertices * sizeof(float), cudaMemcpyDeviceToHost, stream_));
      ARFLUID_CUDA_CHECK(cudaMemcpyAsync(static_cast<void*>(out.normals.data()), normals, 3 * vertices * sizeof(float),
                                         cudaMemcpyDeviceToHost, stream_));
    }
    if (triangles > 0) {
      ARFLUID_CUDA_CHECK(cudaMemcpyAsync(out.indices.data(), indices, 3 * triangles * sizeof(uint32_t),
                                         cudaMemcpyDeviceToHost, stream_));
    }
    mark(4);
    tail = read_back(tail_.data());
  } catch (...) {
    // The copies target the caller's memory: none may still be in flight when it gets control back.
    cudaStreamSynchronize(stream_);
    host::clear_geometry(out);
    throw;
  }
  if (tail.fault != 0) {
    host::clear_geometry(out);
    throw std::logic_error("CudaSurfaceMesher: a triangle used a lattice edge that has no vertex");
  }
  if (vertices > 0) {
    float lo[3], hi[3];
    tail_bounds(tail, lo, hi);
    out.bounds = Eigen::AlignedBox3f(Eigen::Vector3f(lo[0], lo[1], lo[2]), Eigen::Vector3f(hi[0], hi[1], hi[2]));
  }
  phases_.mesh = lap(t);
  components_.remove_small(out, params_.min_component_triangles);
  taubin_.run(out, params_.taubin_steps, params_.taubin_lambda, params_.taubin_mu);
  phases_.host = lap(t);
  if (time_kernels_) {
    phases_.gather = between(0, 1);
    phases_.pass2 = between(2, 3);
    phases_.download = between(3, 4);
  }

  stats_.field_bricks = f.active;
  stats_.surface_bricks = sb.count;
  stats_.box_nodes = int64_t{f.dims[0]} * f.dims[1] * f.dims[2] * kBrickNodes;
}

}  // namespace arfluid::cuda::mesh
