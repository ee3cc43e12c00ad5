// The particle state of one liquid and the per-substep scratch the solver needs.
//
// Flat arrays a GPU kernel can read as they are: `std::vector<Eigen::Vector3f>`
// is packed float3 (12 bytes, contiguous). Particles are kept sorted by grid
// cell (re-sorted whenever the neighbour lists are rebuilt) so neighbours sit
// close in memory; `id` is each particle's stable identity (what files and
// springs refer to) and `index_of_id` its inverse. Neighbour lists have a fixed
// stride (`kNeighbourSlots` per particle: `neighbour_count` ≤ kMaxNeighbours
// used, then the sentinel index size() up to a multiple of four, then a scratch
// slot that the branch-free append writes once the list is full), springs too.
// The sentinel is one record past the particles in the packed copies and the
// pressures: far away (kSentinelPosition on every axis), at rest, pressure 0,
// so a padding slot adds exactly nothing to any pair sum.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sim/team_shares.hpp"

namespace arfluid::sim {

inline constexpr int kMaxNeighbours = 124;
inline constexpr int kNeighbourSlots = kMaxNeighbours + 4;
inline constexpr int kMaxSprings = 64;
inline constexpr float kSentinelPosition = 1e6f;  // m

// Two lists per particle, same layout: the Verlet lists (`neighbours`: within
// h + skin of the build positions, rebuilt every few substeps) and the close
// lists (`close`: the entries of the Verlet list within h + margin at the
// positions of the last density pass), which the other pair passes read while
// they still hold every pair within h (simulation.cpp says when).
enum class ListKind { verlet, close };

// Writes x into a packed record array (x, y, z, 0 per particle).
inline void store_packed(std::vector<float>& packed, size_t i, const Eigen::Vector3f& x) {
  float* r = &packed[4 * i];
  r[0] = x.x();
  r[1] = x.y();
  r[2] = x.z();
}

struct FluidState {
  std::vector<Eigen::Vector3f> x;       // position (m)
  std::vector<Eigen::Vector3f> v;       // velocity (m/s)
  std::vector<uint32_t> id;             // stable particle id
  std::vector<uint32_t> index_of_id;    // id -> current index

  // Substep scratch.
  std::vector<Eigen::Vector3f> x_prev;  // positions at the substep's start
  std::vector<Eigen::Vector3f> x_tmp;   // springs' output / permutation buffer
  std::vector<Eigen::Vector3f> v_tmp;
  std::vector<Eigen::Vector3f> x_build; // positions the neighbour lists were built at
  std::vector<float> density, near_density;
  std::vector<float> surface_gradient;  // |G| of the colour gradient at the last density pass (surface_tension.hpp)
  // P and P_near of particle i at [2i] and [2i + 1] (the sentinel's too: 0):
  // the displacement pass reads both of a neighbour from one cache line.
  std::vector<float> pressures;
  std::vector<uint32_t> neighbours;     // Verlet lists, kNeighbourSlots per particle, indices
  std::vector<uint16_t> neighbour_count;
  std::vector<uint32_t> close;          // close lists, same layout
  std::vector<uint16_t> close_count;
  std::vector<float> pair_weight;       // 1 − r/h per close-list slot, from the density pass
  // Copies for the SIMD loops (simd4.hpp): positions split by axis at the list
  // build (four consecutive particles are one load each; kPad longer, so such
  // loads may run past the last particle), and records of four floats a
  // particle (x, y, z, 0: one load a neighbour), plus the sentinel's. Between substeps `packed_x`
  // and `packed_v` hold x and v (the contacts pass writes them); `packed_pred`
  // holds the predicted positions that the relaxation reads.
  static constexpr size_t kPad = 4;
  std::vector<float> px, py, pz;
  std::vector<float> packed_x, packed_v, packed_pred;
  // The surface normal n̂ (inward) and surface weight ω of each particle at the
  // last density pass (surface_tension.hpp): x, y, z, ω; the sentinel's 0.
  std::vector<float> packed_normal;

  TeamShares shares;  // each thread's particles in the pair passes and contacts

  // Viscoelastic springs (Clavet 2005 §5), kMaxSprings slots per particle.
  std::vector<uint32_t> spring_partner;  // partner's stable id
  std::vector<float> spring_rest;        // rest length L (m)
  std::vector<uint8_t> spring_count;

  // The pair loops' width for this substep (clavet2005.hpp, widest_lanes): 16
  // or 4, set once before its passes so that every pass and thread agrees
  // (the sixteen-lane density pass keeps no pair weights for the next pass).
  int lanes = 4;

  size_t size() const { return x.size(); }
  // The index of the sentinel record that pads neighbour and close lists.
  uint32_t sentinel() const { return static_cast<uint32_t>(size()); }

  const uint32_t* list(ListKind k, size_t i) const {
    return &(k == ListKind::verlet ? neighbours : close)[i * kNeighbourSlots];
  }
  int list_count(ListKind k, size_t i) const { return (k == ListKind::verlet ? neighbour_count : close_count)[i]; }

  void resize(size_t n, bool springs) {
    x.resize(n);
    v.resize(n);
    id.resize(n);
    index_of_id.resize(n);
    x_prev.resize(n);
    x_tmp.resize(n);
    v_tmp.resize(n);
    x_build.resize(n);
    density.resize(n);
    near_density.resize(n);
    surface_gradient.assign(n, 0.0f);
    pressures.assign(2 * (n + 1), 0.0f);
    neighbours.resize(n * kNeighbourSlots);
    neighbour_count.resize(n);
    close.resize(n * kNeighbourSlots);
    close_count.resize(n);
    pair_weight.resize(n * kNeighbourSlots);
    for (std::vector<float>* a : {&px, &py, &pz}) a->assign(n + kPad, 0.0f);
    for (std::vector<float>* a : {&packed_x, &packed_v, &packed_pred, &packed_normal}) a->assign(4 * (n + 1), 0.0f);
    for (std::vector<float>* a : {&packed_x, &packed_pred}) store_packed(*a, n, Eigen::Vector3f::Constant(kSentinelPosition));
    if (springs) {
      spring_partner.resize(n * kMaxSprings);
      spring_rest.resize(n * kMaxSprings);
      spring_count.assign(n, 0);
    }
  }
};

}  // namespace arfluid::sim
