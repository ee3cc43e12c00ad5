// The uniform grid on the device: the GPU twin of sim::NeighbourGrid
// (src/sim/neighbour_grid.hpp), rebuilt in every substep at the predicted
// positions, where the close lists are then made (close_lists.cuh).
//
// Cell index of every particle's predicted position, a stable CUB radix sort
// of (cell, index) pairs, each cell's first sorted index (a search per cell
// from the last substep's start, so an empty region costs one thread per
// cell, not one thread looping over it; cell_start.cuh), then the
// particle arrays re-ordered by cell for coalesced neighbour reads. Within a
// cell particles keep their previous order, so the layout, and every sum over
// it, is the same on every run.
#pragma once

#include <cstddef>
#include <cstdint>

#include <cuda_runtime_api.h>

#include "cuda/sim/device_scene.hpp"

namespace arfluid::cuda::sim {

// Device scratch of the sort, sized once for n particles and the grid's cells.
struct GridBuffers {
  int cells = 0;
  int key_bits = 0;  // bits of the largest cell index: the radix sort sorts no more
  uint32_t* keys = nullptr;
  uint32_t* keys_sorted = nullptr;
  uint32_t* order = nullptr;
  uint32_t* order_sorted = nullptr;
  uint32_t* cell_start = nullptr;  // cells + 1 entries
  void* sort_temp = nullptr;
  size_t sort_temp_bytes = 0;
  float4* x_alt = nullptr;  // re-order targets, swapped with the particles' arrays
  float4* x_pred_alt = nullptr;
  float4* v_alt = nullptr;
  uint32_t* id_alt = nullptr;
};

// The (cell, index) pairs the sort sorts, n of each.
struct SortKeys {
  uint32_t* cell = nullptr;
  uint32_t* order = nullptr;
};

// Bytes of CUB scratch the sort of n keys of `key_bits` bits needs.
size_t sort_temp_bytes(int n, int key_bits);

// Sorts the particles by the cells of p.x_pred and re-orders x, x_pred, id
// and v (p's pointers trade places with the buffers' alternates). A sort
// `in_substep`, between a prediction and a velocities pass, takes the keys
// the prediction wrote into b (clavet2005.hpp) instead of binning x_pred
// itself, and re-orders x_pred alone: nothing reads v until the velocities
// pass has written every particle's (contacts.hpp), and that pass is the
// only one to read x and id, which it takes through p.from and writes sorted
// into p.x_next and p.id_next (at 1 M particles the re-order moves 36 MB of
// the 89 it moved with every array). Enqueued on `stream`.
void sort_particles_by_cell(DeviceParticles& p, const DeviceGrid& grid, GridBuffers& b, bool in_substep,
                            cudaStream_t stream);

// After the velocities pass of a substep is enqueued: x and id become the
// sorted arrays it wrote (p.from and the targets cleared). Nothing where
// there was no sort in a substep since the last call.
void end_sorted_stretch(DeviceParticles& p, GridBuffers& b);

}  // namespace arfluid::cuda::sim
