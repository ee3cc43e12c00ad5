// The particle state of one liquid and the per-substep scratch the solver needs.
//
// Flat arrays a GPU kernel can read as they are: `std::vector<Eigen::Vector3f>`
// is packed float3 (12 bytes, contiguous). Particles are kept sorted by grid
// cell (re-sorted every substep) so neighbours sit close in memory; `id` is each
// particle's stable identity (what files and springs refer to) and
// `index_of_id` its inverse. Neighbour lists have a fixed stride
// (`kNeighbourSlots` per particle: `neighbour_count` ≤ kMaxNeighbours used, then
// the particle's own index up to a multiple of four, then a scratch slot that
// the branch-free append writes once the list is full), springs too.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace arfluid::sim {

inline constexpr int kMaxNeighbours = 96;
inline constexpr int kNeighbourSlots = kMaxNeighbours + 4;
inline constexpr int kMaxSprings = 64;

struct FluidState {
  std::vector<Eigen::Vector3f> x;       // position (m)
  std::vector<Eigen::Vector3f> v;       // velocity (m/s)
  std::vector<uint32_t> id;             // stable particle id
  std::vector<uint32_t> index_of_id;    // id -> current index

  // Substep scratch.
  std::vector<Eigen::Vector3f> x_prev;  // positions at the substep's start
  std::vector<Eigen::Vector3f> x_tmp;   // Jacobi output / permutation buffer
  std::vector<Eigen::Vector3f> v_tmp;
  std::vector<float> density, near_density, pressure, near_pressure;
  std::vector<uint32_t> neighbours;     // kNeighbourSlots per particle, indices
  std::vector<uint16_t> neighbour_count;
  std::vector<float> pair_weight;       // 1 − r/h per neighbour slot, from the density pass
  // Copies of x and v for the SIMD loops (simd4.hpp), made by each pass:
  // positions split by axis (four consecutive particles are one load each; kPad
  // longer, so such loads may run past the last particle), and positions and
  // velocities packed four floats a particle (x, y, z, 0: one load a neighbour).
  static constexpr size_t kPad = 4;
  std::vector<float> px, py, pz;
  std::vector<float> packed_x, packed_v;

  // Viscoelastic springs (Clavet 2005 §5), kMaxSprings slots per particle.
  std::vector<uint32_t> spring_partner;  // partner's stable id
  std::vector<float> spring_rest;        // rest length L (m)
  std::vector<uint8_t> spring_count;

  size_t size() const { return x.size(); }

  void resize(size_t n, bool springs) {
    x.resize(n);
    v.resize(n);
    id.resize(n);
    index_of_id.resize(n);
    x_prev.resize(n);
    x_tmp.resize(n);
    v_tmp.resize(n);
    density.resize(n);
    near_density.resize(n);
    pressure.resize(n);
    near_pressure.resize(n);
    neighbours.resize(n * kNeighbourSlots);
    neighbour_count.resize(n);
    pair_weight.resize(n * kNeighbourSlots);
    for (std::vector<float>* a : {&px, &py, &pz}) a->assign(n + kPad, 0.0f);
    for (std::vector<float>* a : {&packed_x, &packed_v}) a->assign(4 * n, 0.0f);
    if (springs) {
      spring_partner.resize(n * kMaxSprings);
      spring_rest.resize(n * kMaxSprings);
      spring_count.assign(n, 0);
    }
  }
};

}  // namespace arfluid::sim
