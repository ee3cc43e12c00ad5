// The colour field of Fujisawa & Kato 2009, eq. 7, on the GPU: the twin of
// src/mesh/colour_field.cpp and brick_field.cpp, kernel for loop.
//
//   particle_box          the particles' box (finite ones), block partials then one block
//   sort_particles        cell of h of each particle (non-finite: past the last cell),
//                         stable CUB radix sort, cell starts, positions in cell order
//   mark_bricks           every brick with a node within h of a particle
//   number_bricks         slots in linear brick order (CUB exclusive scan), the active list
//   gather_colour_field   per stored brick, one thread per row of 8 nodes, gathering
//                         c_s = Σ V W_cs from the particle cells within h (same order of
//                         terms as the CPU; each warp's rows read the candidates together,
//                         one a lane, and share them by shuffles), and the brick's value range
// All enqueue on `stream`; nothing waits.
#pragma once

#include <cstddef>
#include <cstdint>

#include <cuda_runtime_api.h>

#include "cuda/mesh/device_lattice.hpp"

namespace arfluid::cuda::mesh {

constexpr int kBoxBlocks = 264;  // partial boxes of the first reduction pass

// partial: kBoxBlocks entries of scratch; out: one Box.
void particle_box(const float4* x, int n, Box* partial, Box* out, cudaStream_t stream);

// CUB scratch of the sort of n keys below 2^key_bits, and of an exclusive scan of n ints.
size_t sort_temp_bytes(int n, int key_bits);
size_t scan_temp_bytes(int n);

struct SortBuffers {
  uint32_t* keys = nullptr;
  uint32_t* keys_sorted = nullptr;
  uint32_t* order = nullptr;
  uint32_t* order_sorted = nullptr;
  uint32_t* cell_start = nullptr;  // cells + 1
  float4* sorted = nullptr;
  void* temp = nullptr;
  size_t temp_bytes = 0;
  int key_bits = 1;
};

// Fills b.cell_start and b.sorted for grid g (its origin, cell and dims set).
void sort_particles(const float4* x, int n, const ParticleGrid& g, SortBuffers& b, cudaStream_t stream);

// flags: one int per brick, zeroed here, set to 1 for the bricks within h of a particle.
void mark_bricks(const ParticleGrid& g, int n_finite, float h, const BrickLattice& lattice, int32_t* flags,
                 cudaStream_t stream);

// From the flags: slot_of_brick, active_brick (slots in brick order) and the slot count in *count.
void number_bricks(const BrickLattice& lattice, const int32_t* flags, int32_t* scan, void* temp, size_t temp_bytes,
                   int32_t* slot_of_brick, int32_t* active_brick, int32_t* count, cudaStream_t stream);

// values and range of every slot (lattice.active of them); scale = V · W_cs(0, h).
void gather_colour_field(const ParticleGrid& g, float h, float scale, const BrickLattice& lattice, float* values,
                         float* range, cudaStream_t stream);

}  // namespace arfluid::cuda::mesh
