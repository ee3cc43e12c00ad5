// Harada, Koshizuka, Kawaguchi 2007 wall weight functions, for Clavet's kernels.
//
// A particle at distance d from a wall misses the neighbours that the wall's
// side would have held. Harada replaces them by a function of d alone,
// precomputed once by summing the kernel over a virtual lattice of particles
// (the fluid's own spacing) filling the half-space behind a flat wall:
//   Z_wall(d)      = Σ_w (1 − r_w/h)²            added to ρ      (seed eq. 6)
//   Z_wall_near(d) = Σ_w (1 − r_w/h)³            added to ρ_near
//   G_wall(d)      = Σ_w (1 − r_w/h)  (n·r̂_w)    wall's pressure push
//   G_wall_near(d) = Σ_w (1 − r_w/h)² (n·r̂_w)    wall's near-pressure push
// with r̂_w the unit vector from wall particle w to the particle and n the wall
// normal. The virtual particles sit at −(m+½)·spacing behind the wall, laterally
// on the particle's own lattice column, so a lattice of fluid against the wall
// sees the same sums as one in the interior. Tables are sampled uniformly over
// d ∈ [0, h] and linearly interpolated; d ≤ 0 reads the d = 0 value.
//
// Where two walls meet at a right angle (the container's edges) the quarter-space
// behind both would be counted twice; `edge(d_a, d_b)` gives that overlap's sums
// (push along wall a's normal; swap the arguments for wall b's), which the
// solver subtracts (inclusion-exclusion; the octant behind three walls is left out).
#pragma once

#include <algorithm>
#include <vector>

namespace arfluid::sim {

struct WallSample {
  float density = 0;       // Z_wall
  float near_density = 0;  // Z_wall_near
  float push = 0;          // G_wall
  float near_push = 0;     // G_wall_near
};

class WallWeight {
 public:
  WallWeight() = default;
  WallWeight(float spacing, float h, int samples = 128);

  WallSample at(float d) const noexcept {
    if (d >= h_) return {};
    const float f = std::max(d, 0.0f) * inv_step_;
    const int i = std::min(static_cast<int>(f), samples_ - 2);
    const float w = f - static_cast<float>(i);
    const WallSample& a = table_[i];
    const WallSample& b = table_[i + 1];
    return {a.density + w * (b.density - a.density), a.near_density + w * (b.near_density - a.near_density),
            a.push + w * (b.push - a.push), a.near_push + w * (b.near_push - a.near_push)};
  }

  // Sums over the lattice behind both of two perpendicular walls, at distances d_a, d_b.
  WallSample edge(float d_a, float d_b) const noexcept {
    if (d_a >= h_ || d_b >= h_) return {};
    const float fa = std::max(d_a, 0.0f) * edge_inv_step_, fb = std::max(d_b, 0.0f) * edge_inv_step_;
    const int ia = std::min(static_cast<int>(fa), kEdgeSamples - 2), ib = std::min(static_cast<int>(fb), kEdgeSamples - 2);
    const float wa = fa - static_cast<float>(ia), wb = fb - static_cast<float>(ib);
    auto at = [&](int a, int b) -> const WallSample& { return edge_[a * kEdgeSamples + b]; };
    auto mix = [&](float WallSample::*f) {
      return (1 - wa) * ((1 - wb) * at(ia, ib).*f + wb * at(ia, ib + 1).*f) + wa * ((1 - wb) * at(ia + 1, ib).*f + wb * at(ia + 1, ib + 1).*f);
    };
    return {mix(&WallSample::density), mix(&WallSample::near_density), mix(&WallSample::push), mix(&WallSample::near_push)};
  }

  float radius() const noexcept { return h_; }
  const std::vector<WallSample>& table() const noexcept { return table_; }
  // The edge table: kEdgeSamples² samples over [0, h]², index a * kEdgeSamples + b.
  static constexpr int kEdgeSamples = 48;
  const std::vector<WallSample>& edge_table() const noexcept { return edge_; }

 private:
  float h_ = 0;
  float inv_step_ = 0;
  int samples_ = 0;
  std::vector<WallSample> table_;
  float edge_inv_step_ = 0;
  std::vector<WallSample> edge_;  // kEdgeSamples² over [0, h]², index a * kEdgeSamples + b
};

// Clavet's density sums ρ0 = Σ_j (1−r/h)², ρ_near0 = Σ_j (1−r/h)³ of a particle
// inside an infinite cubic lattice of the given spacing (itself excluded).
struct LatticeDensity {
  double density = 0;
  double near_density = 0;
  double first_moment = 0;   // Σ_j (1−r/h)·r: fixes the sound speed for a stiffness (parameters.cpp)
  double second_moment = 0;  // Σ_j (1−r/h)²·r: the near pressure's share of the stress (parameters.cpp)
};
LatticeDensity lattice_density(float spacing, float h);

}  // namespace arfluid::sim
