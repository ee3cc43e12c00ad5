// Cell index, CUB radix sort, cell starts and re-order (see neighbour_grid.hpp).
#include "cuda/sim/neighbour_grid.hpp"

#include <utility>

#include <cub/device/device_radix_sort.cuh>

#include "cuda/cell_start.cuh"
#include "cuda/cuda_check.hpp"
#include "cuda/sim/grid_search.cuh"

namespace arfluid::cuda::sim {

namespace {

constexpr int kBlock = 256;

int blocks(int n) { return (n + kBlock - 1) / kBlock; }

__global__ void cell_index_kernel(const float4* x, int n, DeviceGrid g, uint32_t* keys, uint32_t* order) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  keys[i] = linear_cell(g, xyz(x[i]));
  order[i] = static_cast<uint32_t>(i);
}

// Every array (the first sort), or x_pred alone (a substep's: in_substep).
template <bool All>
__global__ void reorder_kernel(const uint32_t* order, DeviceParticles p, float4* x_out, float4* x_pred_out,
                               float4* v_out, uint32_t* id_out) {
  const int k = blockIdx.x * blockDim.x + threadIdx.x;
  if (k >= p.n) return;
  const uint32_t from = order[k];
  x_pred_out[k] = p.x_pred[from];
  if (All) {
    x_out[k] = p.x[from];
    v_out[k] = p.v[from];
    id_out[k] = p.id[from];
  }
}

}  // namespace

size_t sort_temp_bytes(int n, int key_bits) {
  size_t bytes = 0;
  ARFLUID_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(nullptr, bytes, static_cast<const uint32_t*>(nullptr),
                                                     static_cast<uint32_t*>(nullptr), static_cast<const uint32_t*>(nullptr),
                                                     static_cast<uint32_t*>(nullptr), n, 0, key_bits));
  return bytes;
}

void sort_particles_by_cell(DeviceParticles& p, const DeviceGrid& grid, GridBuffers& b, bool in_substep,
                            cudaStream_t stream) {
  const int n = p.n;
  if (!in_substep) {
    cell_index_kernel<<<blocks(n), kBlock, 0, stream>>>(p.x_pred, n, grid, b.keys, b.order);
    ARFLUID_CUDA_CHECK(cudaGetLastError());
  }
  size_t temp_bytes = b.sort_temp_bytes;
  ARFLUID_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(b.sort_temp, temp_bytes, b.keys, b.keys_sorted, b.order,
                                                     b.order_sorted, n, 0, b.key_bits, stream));
  cell_start_from_last_kernel<<<blocks(b.cells + 1), kBlock, 0, stream>>>(b.keys_sorted, n, b.cells, b.cell_start);
  ARFLUID_CUDA_CHECK(cudaGetLastError());
  if (!in_substep) {
    reorder_kernel<true><<<blocks(n), kBlock, 0, stream>>>(b.order_sorted, p, b.x_alt, b.x_pred_alt, b.v_alt, b.id_alt);
    std::swap(p.v, b.v_alt);
    std::swap(p.x, b.x_alt);
    std::swap(p.id, b.id_alt);
  } else {
    reorder_kernel<false><<<blocks(n), kBlock, 0, stream>>>(b.order_sorted, p, b.x_alt, b.x_pred_alt, b.v_alt, b.id_alt);
    p.from = b.order_sorted;
    p.x_next = b.x_alt;
    p.id_next = b.id_alt;
  }
  ARFLUID_CUDA_CHECK(cudaGetLastError());
  std::swap(p.x_pred, b.x_pred_alt);
}

void end_sorted_stretch(DeviceParticles& p, GridBuffers& b) {
  if (p.from == nullptr) return;
  std::swap(p.x, b.x_alt);
  std::swap(p.id, b.id_alt);
  p.from = nullptr;
  p.x_next = nullptr;
  p.id_next = nullptr;
}

}  // namespace arfluid::cuda::sim
