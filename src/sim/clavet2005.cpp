// The Clavet 2005 substep kernels in gather form (see clavet2005.hpp).
#include "sim/clavet2005.hpp"

#include <algorithm>
#include <cmath>

#include "sim/neighbour_grid.hpp"

namespace arfluid::sim {

namespace {

using Eigen::Vector3f;

// Two particles closer than this (relative to h) have no usable direction; the
// guard pushes them apart along ±z by index order, the same from both sides.
constexpr float kMinSeparation = 1e-5f;

struct Pair {
  float w;        // 1 − r/h, clamped at 0 beyond h
  Vector3f unit;  // r̂_ij, from i towards j
};

// Branch-free: neighbour lists hold pairs slightly beyond h, which get w = 0.
inline Pair pair_of(const Vector3f& xi, const Vector3f& xj, uint32_t i, uint32_t j, float inv_h) {
  const Vector3f d = (xj - xi) * inv_h;
  const float q = std::sqrt(d.squaredNorm());
  Pair out;
  out.w = std::max(1.0f - q, 0.0f);
  // One division, not three.
  out.unit = q > kMinSeparation ? Vector3f(d * (1.0f / q)) : Vector3f(0.0f, 0.0f, i < j ? 1.0f : -1.0f);
  return out;
}

// Calls f(z, n) for every wall within h of x, z its wall-weight sums and n the
// direction they push along: container faces (n into the liquid) with their
// edges' double-counted overlap taken off, and solids (n the outward normal).
template <class F>
inline void for_each_wall(const Boundaries& b, const Vector3f& x, float h, F&& f) {
  const WallWeight& ww = *b.wall_weight;
  float d[3];
  float sign[3];
  bool near[3];
  for (int a = 0; a < 3; ++a) {
    const float d_lo = x[a] - b.container.min[a];
    const float d_hi = b.container.max[a] - x[a];
    // At most one face per axis is within h in any container wider than 2h.
    d[a] = std::min(d_lo, d_hi);
    sign[a] = d_lo <= d_hi ? 1.0f : -1.0f;
    near[a] = d[a] < h;
    if (d_lo < h) f(ww.at(d_lo), Vector3f(Vector3f::Unit(a)));
    if (d_hi < h) f(ww.at(d_hi), Vector3f(-Vector3f::Unit(a)));
  }
  for (int a = 0; a < 3; ++a) {
    for (int c = a + 1; c < 3; ++c) {
      if (!near[a] || !near[c]) continue;
      const WallSample ea = ww.edge(d[a], d[c]), ec = ww.edge(d[c], d[a]);
      f(WallSample{-ea.density, -ea.near_density, -ea.push, -ea.near_push}, Vector3f(sign[a] * Vector3f::Unit(a)));
      f(WallSample{0.0f, 0.0f, -ec.push, -ec.near_push}, Vector3f(sign[c] * Vector3f::Unit(c)));
    }
  }
  for (const Solid& solid : b.solids) {
    if ((x - solid.t_world_solid).norm() - solid.bounding_radius() >= h) continue;
    const SdfSample sdf = solid.sample(x);
    if (sdf.distance < h) f(ww.at(sdf.distance), sdf.normal);
  }
}

}  // namespace

void BuildNeighbourLists(FluidState& s, const NeighbourGrid& grid, float radius, uint64_t& overflow) {
  const int n = static_cast<int>(s.size());
  const float r2 = radius * radius;
  const Eigen::Vector3f reach = Eigen::Vector3f::Constant(radius);
  uint64_t dropped = 0;
  // Particles are sorted by cell (grid.sorted_ids is the identity), so a row of
  // cells is one contiguous index range and the scan streams through memory.
#pragma omp parallel for schedule(static) reduction(+ : dropped)
  for (int i = 0; i < n; ++i) {
    const Vector3f xi = s.x[i];
    uint32_t* list = &s.neighbours[static_cast<size_t>(i) * kMaxNeighbours];
    int count = 0;
    const Eigen::Vector3i lo = grid.cell_of(xi - reach), hi = grid.cell_of(xi + reach);
    for (int ck = lo.z(); ck <= hi.z(); ++ck) {
      for (int cj = lo.y(); cj <= hi.y(); ++cj) {
        const uint32_t row = grid.linear(0, cj, ck);
        const uint32_t begin = grid.cell_start[row + lo.x()], end = grid.cell_start[row + hi.x() + 1];
        for (uint32_t j = begin; j < end; ++j) {
          // Branch-free append (the test is unpredictable); the last slot absorbs overflow.
          list[std::min(count, kMaxNeighbours - 1)] = j;
          count += static_cast<int>(j != static_cast<uint32_t>(i)) & static_cast<int>((s.x[j] - xi).squaredNorm() < r2);
        }
      }
    }
    dropped += static_cast<uint64_t>(std::max(count - kMaxNeighbours, 0));
    s.neighbour_count[i] = static_cast<uint16_t>(std::min(count, kMaxNeighbours));
  }
  overflow += dropped;
}

void ApplyViscosityAndPredict(FluidState& s, const SimParameters& p, float dt) {
  const int n = static_cast<int>(s.size());
  const float inv_h = 1.0f / p.h;
  const Vector3f dv_gravity = dt * p.gravity;
  const bool viscous = p.viscosity_linear > 0.0f || p.viscosity_quadratic > 0.0f;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    const Vector3f xi = s.x[i], vi = s.v[i];
    Vector3f dv = Vector3f::Zero();
    if (viscous) {
      const uint32_t* list = &s.neighbours[static_cast<size_t>(i) * kMaxNeighbours];
      for (int k = 0; k < s.neighbour_count[i]; ++k) {
        const uint32_t j = list[k];
        const Pair pr = pair_of(xi, s.x[j], i, j, inv_h);
        // Inward-only: separating pairs (u < 0) feel no viscosity.
        const float u = std::max((vi - s.v[j]).dot(pr.unit), 0.0f);
        dv -= (0.5f * dt * pr.w * (p.viscosity_linear * u + p.viscosity_quadratic * u * u)) * pr.unit;
      }
    }
    const Vector3f v_new = vi + dv + dv_gravity;
    s.v_tmp[i] = v_new;
    s.x_prev[i] = xi;
    s.x_tmp[i] = xi + dt * v_new;
  }
  s.v.swap(s.v_tmp);
  s.x.swap(s.x_tmp);
}

void ApplyViscoelasticSprings(FluidState& s, const SimParameters& p, float dt) {
  const int n = static_cast<int>(s.size());
  const float h = p.h, inv_h = 1.0f / p.h;
  const float dt2k = dt * dt * p.spring_stiffness;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    const Vector3f xi = s.x[i];
    uint32_t* partner = &s.spring_partner[static_cast<size_t>(i) * kMaxSprings];
    float* rest = &s.spring_rest[static_cast<size_t>(i) * kMaxSprings];
    int count = s.spring_count[i];
    // Alg. 4: a spring for every neighbour pair that has none, at rest length r.
    const uint32_t* list = &s.neighbours[static_cast<size_t>(i) * kMaxNeighbours];
    for (int k = 0; k < s.neighbour_count[i] && count < kMaxSprings; ++k) {
      const uint32_t j = list[k];
      const float r = (s.x[j] - xi).norm();
      if (r >= h) continue;
      const uint32_t jid = s.id[j];
      if (std::find(partner, partner + count, jid) != partner + count) continue;
      partner[count] = jid;
      rest[count] = r;
      ++count;
    }
    // Alg. 4: plastic yield of the rest length, removal past h; Alg. 3: displacement.
    Vector3f dx = Vector3f::Zero();
    int kept = 0;
    for (int k = 0; k < count; ++k) {
      const uint32_t j = s.index_of_id[partner[k]];
      const Vector3f d = s.x[j] - xi;
      const float r = d.norm();
      float L = rest[k];
      const float tolerable = p.yield_ratio * L;
      if (r > L + tolerable) {
        L += dt * p.plasticity * (r - L - tolerable);
      } else if (r < L - tolerable) {
        L -= dt * p.plasticity * (L - tolerable - r);
      }
      // Removed past h (Alg. 4), and once the ends are no longer neighbours: then
      // no particle holds more springs than neighbours, so both ends always agree.
      if (L > h || r >= h) continue;
      const Vector3f unit = r > kMinSeparation * h ? Vector3f(d / r) : Vector3f(0.0f, 0.0f, i < static_cast<int>(j) ? 1.0f : -1.0f);
      dx -= (0.5f * dt2k * (1.0f - L * inv_h) * (L - r)) * unit;
      partner[kept] = partner[k];
      rest[kept] = L;
      ++kept;
    }
    s.spring_count[i] = static_cast<uint8_t>(kept);
    s.x_tmp[i] = xi + dx;
  }
  s.x.swap(s.x_tmp);
}

void DoubleDensityRelaxation(FluidState& s, const SimParameters& p, const Boundaries& b, float dt) {
  const int n = static_cast<int>(s.size());
  const float h = p.h, inv_h = 1.0f / p.h;
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      const Vector3f xi = s.x[i];
      float rho = 0, rho_near = 0;
      const uint32_t* list = &s.neighbours[static_cast<size_t>(i) * kMaxNeighbours];
      float* weight = &s.pair_weight[static_cast<size_t>(i) * kMaxNeighbours];
      for (int k = 0; k < s.neighbour_count[i]; ++k) {
        const float w = std::max(1.0f - (s.x[list[k]] - xi).norm() * inv_h, 0.0f);
        weight[k] = w;
        rho += w * w;
        rho_near += w * w * w;
      }
      for_each_wall(b, xi, h, [&](const WallSample& z, const Vector3f&) {
        rho += z.density;
        rho_near += z.near_density;
      });
      s.density[i] = rho;
      s.near_density[i] = rho_near;
      s.pressure[i] = p.stiffness * (rho - p.rest_density);
      s.near_pressure[i] = p.near_stiffness * rho_near;
    }
    const float dt2 = dt * dt;
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      const Vector3f xi = s.x[i];
      const float Pi = s.pressure[i], Pni = s.near_pressure[i];
      Vector3f dx = Vector3f::Zero();
      const uint32_t* list = &s.neighbours[static_cast<size_t>(i) * kMaxNeighbours];
      const float* weight = &s.pair_weight[static_cast<size_t>(i) * kMaxNeighbours];
      for (int k = 0; k < s.neighbour_count[i]; ++k) {
        const uint32_t j = list[k];
        // r = h (1 − w) from the density pass: the direction needs no second square root.
        const float w = weight[k];
        const Vector3f d = s.x[j] - xi;
        const float r = h * (1.0f - w);
        const Vector3f unit = r > kMinSeparation * h ? Vector3f(d * (1.0f / r)) : Vector3f(0.0f, 0.0f, static_cast<uint32_t>(i) < j ? 1.0f : -1.0f);
        dx -= (0.5f * dt2 * ((Pi + s.pressure[j]) * w + (Pni + s.near_pressure[j]) * w * w)) * unit;
      }
      for_each_wall(b, xi, h, [&](const WallSample& z, const Vector3f& normal) {
        dx += (dt2 * (Pi * z.push + Pni * z.near_push)) * normal;
      });
      s.x_tmp[i] = xi + dx;
    }
  }
  s.x.swap(s.x_tmp);
}

}  // namespace arfluid::sim
