// The Clavet 2005 passes as CUDA kernels (see clavet2005.hpp).
#include "cuda/sim/clavet2005.hpp"

#include <type_traits>

#include "cuda/cuda_check.hpp"
#include "cuda/launch.cuh"
#include "cuda/sim/close_lists.cuh"
#include "cuda/sim/grid_search.cuh"
#include "cuda/sim/totals.cuh"
#include "cuda/sim/velocity_and_contact.cuh"
#include "cuda/sim/wall_weight.cuh"
#include "sim/surface_tension.hpp"

namespace arfluid::cuda::sim {

namespace {

constexpr int kBlock = 128;
// Two particles closer than this (relative to h) have no usable direction; they
// are pushed apart along ±z by index order, the same from both sides (as on the CPU).
constexpr float kMinSeparation = 1e-5f;

int blocks(int n) { return (n + kBlock - 1) / kBlock; }

// Whether the one-thread kernels between the passes are launched to overlap
// the pass before them (cuda/launch.cuh, CudaOptions::programmatic_launch).
bool programmatic(const DeviceParams& c) { return c.programmatic_launch != 0; }

// Each pair pass has two kernels over one body. As compiled without bounds
// they take 51–61 registers a thread, so an SM holds 8–9 blocks of them
// (50–56 % occupancy), which leaves the passes waiting on their loads once
// every SM has several waves of blocks to run (Nsight Compute,
// profiling/cuda.md, session 17). For such scenes (CudaOptions::wide_particles
// and more) the `wide` kernels are built for kWideBlocks blocks an SM: ptxas keeps
// them to 48 registers (the relaxation: kRelaxationWideBlocks below), and the
// list-making pass stages 40 slots in shared memory instead of 47. At 1 M
// particles: 1.60 against 1.69 ms a substep; at 100 k the spills cost more
// than the occupancy gives (0.44 against 0.37–0.41 ms), so smaller scenes
// keep the kernels without bounds.
constexpr int kWideBlocks = 10;
// The relaxation's wide kernel reads its lists ahead (visit_list_by_fours_ahead),
// for which 48 registers spill 100 bytes: built for 8 blocks an SM it has 64
// and no spills, and at 1 M particles its passes take 0.188 / 0.198 ms
// against 0.194 / 0.205 at 10 blocks without the read-ahead (0.187 / 0.248
// against 0.192 / 0.270 in the splash; profiling/cuda.md, session 21).
// Without the read-ahead, 8 blocks lost (session 19).
constexpr int kRelaxationWideBlocks = 8;

// ω = clamp((|G| − g₀)/g₀, 0, 1): csf::surface_weight on the device.
__device__ inline float surface_weight(float g) {
  constexpr float g0 = arfluid::sim::csf::kSurfaceGradient;
  return fminf(fmaxf((g - g0) / g0, 0.0f), 1.0f);
}

// Zero-weight pairs: past h, w = max(1 − r/h, 0) = 0 and every term a pair
// adds is an exact zero for finite pressures. So the passes that read the
// close lists (whose entries lie within h plus the lists' margin and the
// motion since) run each entry's body without a distance test or a w = 0
// test: the same terms, and exact zeros for the few entries past h, so the
// same bits, where a branch in every entry kept the compiler from
// overlapping one entry's arithmetic with the next's (at 1 M particles the
// relaxation 0.162 against 0.170 ms, the densities 0.103 against 0.108, the
// last relaxation with the contacts 0.203 against 0.210; profiling/cuda.md,
// session 23). Where such a pass searches the grid instead,
// for_each_close passes on only the candidates within h (close_lists.cuh).
//
// A pair's distance r and 1/r from one reciprocal square root of |d|² (a
// hardware approximation, within 2 ulp) in place of an IEEE square root and
// division, about a fifth of a pair's instructions; the CPU takes the
// correctly rounded ones, the tests compare the two within float tolerance.
struct Separation {
  float r, inv_r;
};
// The approximation itself (MUFU.RSQ), without the scaling rsqrtf wraps it
// in for a denormal d²: the same bits for every other d², six instructions
// a pair fewer (at 1 M particles 0.03 ms a substep in the list-making pass,
// a few µs in each other pair pass; profiling/cuda.md, session 22). A
// denormal d² (below 1.2e-38 m²) would take two particles within 1e-19 m of
// each other; any d² below kTinySeparation2 is taken as two particles at one
// point (r = 0), as d² = 0 is.
constexpr float kTinySeparation2 = 1e-30f;
__device__ inline float rsqrt_normal(float d2) {
  float inv;
  asm("rsqrt.approx.ftz.f32 %0, %1;" : "=f"(inv) : "f"(d2));
  return inv;
}
__device__ inline Separation separation(float3 d) {
  const float d2 = dot(d, d);
  const float inv_r = d2 > kTinySeparation2 ? rsqrt_normal(d2) : 0.0f;
  return {d2 * inv_r, inv_r};
}

// The density kernel's weight w = max(1 − r/h, 0) from |d|² alone, as
// 1 − √(|d|²/h²) with the hardware square root (MUFU.SQRT, within 2 ulp; 0 at
// d = 0): the density passes need no 1/r, and separation()'s guard of a tiny
// d², its reciprocal square root, the product r = d² · 1/r and the load of 1/h
// were seven instructions a pair where this is four (at 1 M particles on an
// H200 the list-making pass 0.340 against 0.352 ms, a substep 1.023 against
// 1.036; the same done in the relaxation and the viscosity gained nothing
// there: profiling/cuda.md, session 27). The CPU takes r = √|d|² correctly
// rounded; the tests compare the two within float tolerance.
__device__ inline float density_weight(float d2, const DeviceParams& c) {
  return fmaxf(1.0f - approx_sqrt(d2 * c.inv_h2), 0.0f);
}

__device__ inline float3 unit_or_z(float3 d, Separation s, float min_r, uint32_t j, uint32_t i) {
  if (s.r > min_r) return s.inv_r * d;
  return make_float3(0.0f, 0.0f, j > i ? 1.0f : -1.0f);
}

// The viscosity's pairs run first with e = d / r alone, noting in `near`
// whether any pair lay within min_r (where unit_or_z gives ±z instead); only
// a particle with such a pair runs its pairs again through unit_or_z. The
// same e for every other pair, so the same bits, where unit_or_z's selects
// in every entry cost about six instructions (at 1 M particles on an H100 the
// pass 0.160 against 0.163 ms, and its wide kernel no longer spills; the same
// done in the relaxation lost there: profiling/cuda.md, session 26).
struct UnitNotingNear {
  float min_r;
  bool& near;
  __device__ float3 operator()(float3 d, Separation s, uint32_t) const {
    near |= !(s.r > min_r);
    return s.inv_r * d;
  }
};
struct UnitOrZ {
  float min_r;
  uint32_t i;
  __device__ float3 operator()(float3 d, Separation s, uint32_t j) const { return unit_or_z(d, s, min_r, j, i); }
};

// The neighbours at x come from the last substep's lists (or its grid, with
// the reach widened by the motion since), before this substep's sort.
__device__ __forceinline__ void viscosity_and_predict_body(DeviceParticles p, DeviceGrid g, DeviceParams c, float dt,
                                                           DeviceTotals* totals, SortKeys keys) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  const bool all_fresh = lists_fresh_counted(totals, c);
  if (i < p.n) {
    const float3 xi = xyz(p.x[i]), vi = xyz(p.v[i]);
    const bool fresh = list_holds_counted(p, g, c, totals, all_fresh, i, xi);
    float3 dv = make_float3(0.0f, 0.0f, 0.0f);
    if (c.viscosity_linear > 0.0f || c.viscosity_quadratic > 0.0f) {
      const float half_dt = 0.5f * dt;
      const auto pairs = [&](auto unit) {
        dv = make_float3(0.0f, 0.0f, 0.0f);
        for_each_close(p, g, i, xi, c.h + list_drift(totals), c.h, fresh, p.x, [&](uint32_t j, float3 xj) {
          const float3 d = xj - xi;
          const Separation sep = separation(d);
          const float r = sep.r;
          // A pair past h (w = 0) adds exact zeros (zero-weight pairs, above).
          const float w = fmaxf(1.0f - r * c.inv_h, 0.0f);
          const float3 e = unit(d, sep, j);
          // Inward-only: separating pairs (u < 0) feel no viscosity.
          const float u = fmaxf(dot(vi - xyz(__ldg(&p.v[j])), e), 0.0f);
          dv -= (half_dt * w * (c.viscosity_linear * u + c.viscosity_quadratic * u * u)) * e;
        });
      };
      bool near = false;
      pairs(UnitNotingNear{kMinSeparation * c.h, near});
      if (near) pairs(UnitOrZ{kMinSeparation * c.h, static_cast<uint32_t>(i)});
    }
    const float3 v_new = vi + dv + dt * make_float3(c.gravity[0], c.gravity[1], c.gravity[2]);
    const float3 x_new = xi + dt * v_new;
    p.x_pred[i] = record(x_new);
    // The sort's keys (neighbour_grid.hpp): x_pred's cell, and i.
    keys.cell[i] = linear_cell(g, x_new);
    keys.order[i] = static_cast<uint32_t>(i);
  }
}

// The first kStagedSlots entries of a list being made are kept in shared
// memory, one column a thread (bank = thread, whatever the entry), and
// written out after the search slot by slot, where a warp's 32 stores are one
// line (close_slot); written as found, each store went to its own line. 47
// slots and the spare row (24 KB a block) hold nearly every list; the wide
// kernel keeps 40 and the spare (20.5 KB), so that kWideBlocks blocks fit in
// an SM's shared memory (measured before the spare row: at 1 M particles
// its pass took 0.473 ms against 0.482 with 32 slots; 48 slots at 8 or 9
// blocks an SM 0.479 / 0.487; profiling/cuda.md, session 21).
constexpr uint32_t kStagedSlots = 47, kWideStagedSlots = 40;

// MakeLists: the substep's first density pass, which searches the grid and
// writes the close lists (close_lists.cuh); the others read them where fresh.
template <bool MakeLists, uint32_t StagedSlots>
__device__ __forceinline__ void densities_body(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b,
                                               DeviceTotals* totals) {
  constexpr bool make_lists = MakeLists;
  constexpr uint32_t kStagedSlots = StagedSlots;
  // One row more than the staged slots: a list's entries past them are
  // staged there too, and overwritten (they go to global memory as found, up
  // to kCloseSlots; a longer list is marked kNoList), so that staging needs
  // no branch (at 1 M particles on an H100 the pass 0.368 against 0.385 ms;
  // profiling/cuda.md, session 26).
  __shared__ uint32_t staged[MakeLists ? kStagedSlots + 1 : 1][kBlock];
  // Slot k's address in the shared window (a 32-bit offset), stored to with
  // st.shared: through a pointer the compiler rebuilt the window's base from
  // SR_CgaCtaId at every store, four instructions a listed entry (at 1 M
  // particles on an H200 the pass 0.351 against 0.367 ms; profiling/cuda.md,
  // session 27). The asm is volatile with a memory clobber, so the flush's
  // reads below come after every store.
  const uint32_t staged_slots =
      static_cast<uint32_t>(__cvta_generic_to_shared(&staged[0][threadIdx.x]));  // slot k at + 4 k kBlock
  const bool all_fresh = !make_lists && lists_fresh_counted(totals, c);
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= p.n) return;
  const float3 xi = xyz(p.x_pred[i]);
  const bool fresh = !make_lists && list_holds_counted(p, g, c, totals, all_fresh, i, xi);
  const bool tension = c.csf_force > 0.0f;
  const float list_radius = c.h + totals->list_margin;
  uint32_t listed = 0;
  float rho = 0.0f, rho_near = 0.0f;
  float3 G = make_float3(0.0f, 0.0f, 0.0f);
  const float counted = make_lists ? list_radius : c.h;  // past it a candidate adds nothing
  const float reach = counted + list_drift(totals);
  const auto pair = [&](uint32_t j, float3 xj) {
    const float3 d = xj - xi;
    // Making the lists, the grid's candidates: the ~3/4 beyond() the lists'
    // radius (grid_search.cuh), whose every term is exactly zero (w = 1 − r/h
    // ≤ 0 past h, and not listed past the radius), cost a load and a dot
    // product. Reading them, no test (zero-weight pairs, above).
    if (make_lists && beyond(d, counted)) return;
    // The grid search (make_lists) meets i itself too, within reach (d = 0):
    // tested here, after the distance, the ~4/5 of candidates beyond reach
    // skip the test (at 1 M particles 0.425 against 0.433 ms).
    if (make_lists && j == static_cast<uint32_t>(i)) return;
    // Every candidate not beyond() the lists' radius is listed: those past
    // it by less than beyond()'s 1e-5 widening too, which lie past h and add
    // exact zeros in the passes that read the lists, so the same bits, where
    // a test of r against the radius cost every listed pair a compare, a
    // branch and its barrier (at 1 M particles on an H200 the pass 0.383
    // against 0.407 ms; profiling/cuda.md, session 26).
    if (make_lists) {
      asm volatile("st.shared.u32 [%0], %1;" ::"r"(staged_slots + min(listed, kStagedSlots) * (4u * kBlock)), "r"(j)
                   : "memory");
      if (listed >= kStagedSlots && listed < kCloseSlots) p.close[close_slot(p, i, listed)] = j;
      ++listed;
    }
    const float w = density_weight(dot(d, d), c);
    rho += w * w;
    rho_near += w * w * w;
    if (tension) {
      // The colour gradient G_i = Σ u² (x_j − x_i) / h, u = 1 − q² = w (2 − w) (surface_tension.hpp).
      const float u = w * (2.0f - w);
      G += (u * u) * d;
    }
  };
  if (make_lists) {
    for_each_candidate_at(g, xi, reach, p.x_pred, pair);
  } else {
    for_each_close(p, g, i, xi, reach, counted, fresh, p.x_pred, pair);
  }
  if (tension) {
    G = c.inv_h * G;
    const float gn = norm(G);
    const float omega = surface_weight(gn);
    const float3 unit = omega > 0.0f ? (1.0f / gn) * G : make_float3(0.0f, 0.0f, 0.0f);
    p.normal[i] = make_float4(unit.x, unit.y, unit.z, omega);
    p.surface_gradient[i] = gn;
  }
  for_each_wall(b, xi, c.h, 0.0f, [&](float4 z, float3, float) {
    rho += z.x;
    rho_near += z.y;
  });
  if (make_lists) {
    for (uint32_t k = 0; k < min(listed, kStagedSlots); ++k) p.close[close_slot(p, i, k)] = staged[k][threadIdx.x];
    p.close_count[i] = listed <= kCloseSlots ? listed : kNoList;
    p.x_list[i] = record(xi);
  }
  p.density[i] = rho;
  p.pressures[i] = make_float2(c.stiffness * (rho - c.pressure_density), c.near_stiffness * rho_near);
}

// Particle i's position after the relaxation, x_pred + the displacement.
__device__ __forceinline__ float3 relaxed_position(const DeviceParticles& p, const DeviceGrid& g,
                                                   const DeviceParams& c, const DeviceBoundaries& b, float dt,
                                                   DeviceTotals* totals, bool all_fresh, int i) {
  const float3 xi = xyz(p.x_pred[i]);
  const bool fresh = list_holds_counted(p, g, c, totals, all_fresh, i, xi);
  const float2 Pi2 = p.pressures[i];
  const float Pi = Pi2.x, Pni = Pi2.y;
  const float dt2 = dt * dt, half_dt2 = 0.5f * dt2;
  const float4 ni = c.csf_force > 0.0f ? p.normal[i] : make_float4(0.0f, 0.0f, 0.0f, 0.0f);
  const bool surface = ni.w > 0.0f;
  const float3 n_i = xyz(ni);
  float3 dx = make_float3(0.0f, 0.0f, 0.0f);
  float knum = 0.0f, kden = 0.0f;
  // The pairs' loop in two forms, with the curvature's sums and without,
  // chosen for the whole warp: with them where any of its particles is on
  // the surface (the others' sums go unused), else without. As one loop
  // with `if (surface)` inside, the compiler predicated the curvature's
  // loads and arithmetic into every entry, so that the bulk still issued
  // them (72 of the 238 instructions of four entries in the wide kernel's
  // SASS); chosen a particle at a time, a warp holding both kinds ran both
  // loops. At 1 M particles on an H100 a substep 1.127 against 1.156 ms,
  // 1.226 against 1.247 in the splash (one a particle: 1.138 and 1.270;
  // profiling/cuda.md, session 25).
  const auto pairs = [&](auto with_curvature) {
    for_each_close(p, g, i, xi, c.h + list_drift(totals), c.h, fresh, p.x_pred, [&](uint32_t j, float3 xj) {
      const float3 d = xj - xi;
      const Separation sep = separation(d);
      const float r = sep.r;
      const float w = fmaxf(1.0f - r * c.inv_h, 0.0f);  // w = 0 past h: zeros (zero-weight pairs, above)
      const float3 e = unit_or_z(d, sep, kMinSeparation * c.h, j, static_cast<uint32_t>(i));
      const float2 Pj = __ldg(&p.pressures[j]);
      const float push = half_dt2 * ((Pi + Pj.x) * w + (Pni + Pj.y) * w * w);
      dx -= push * e;
      if constexpr (decltype(with_curvature)::value) {
        // Curvature: ∇·n̂ = 2 Σ f (n̂_j − n̂_i)·d / Σ f (r² − (d·n̂_i)²), f = ω_j w², over surface neighbours.
        const float4 nj = __ldg(&p.normal[j]);
        const float f = nj.w * w * w;
        const float dn = dot(d, n_i);
        knum += f * dot(xyz(nj) - n_i, d);
        kden += f * (dot(d, d) - dn * dn);
      }
    });
  };
  if (__any_sync(__activemask(), surface)) {
    pairs(std::true_type{});
  } else {
    pairs(std::false_type{});
  }
  if (surface) {
    // CSF (surface_tension.hpp): a = σ κ n̂ ω |G| / (S ρ_m s), κ = −∇·n̂.
    const float kappa =
        fminf(fmaxf(-2.0f * knum / fmaxf(kden, c.min_curvature_support), -c.max_curvature), c.max_curvature);
    dx += (dt2 * c.csf_force * kappa * ni.w * p.surface_gradient[i]) * n_i;
  }
  // The gradient of the pairs' energy (the particle's own P), as on the CPU
  // (src/sim/README.md), and the adhesion's pull toward the wall.
  const float dt2_adhesion = dt2 * c.adhesion_acceleration;
  for_each_wall(b, xi, c.h, c.container_adhesion, [&](float4 z, float3 n, float adhesion) {
    dx += (half_dt2 * (Pi * z.z + Pni * z.w) - dt2_adhesion * adhesion) * n;
  });
  return xi + dx;
}

__device__ __forceinline__ void relaxation_displacements_body(DeviceParticles p, DeviceGrid g, DeviceParams c,
                                                              DeviceBoundaries b, float dt, DeviceTotals* totals) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  const bool all_fresh = lists_fresh_counted(totals, c);
  float moved2 = 0.0f;
  if (i < p.n) {
    const float3 x = relaxed_position(p, g, c, b, dt, totals, all_fresh, i);
    p.x_relaxed[i] = record(x);
    const float3 off_list = x - xyz(p.x_list[i]);
    moved2 = dot(off_list, off_list);
    // The next pass's marks (fold_relaxed_drift or start_contacts makes them current).
    mark_if_mover(g, c, totals, moved2, x, totals->marks_stamp + 1);
  }
  // Its own field: this kernel's search reads drift2.
  max_float(&totals->relaxed_drift2_bits, moved2);
}

// The last relaxation pass and then, in the same thread, the particle's
// velocity and contacts (velocity_and_contact.cuh): one pass over the
// particles fewer. Its marks and largest drift, like a relaxation pass's,
// become current in fold_relaxed_drift.
__device__ __forceinline__ void relaxation_and_contacts_body(DeviceParticles p, DeviceGrid g, DeviceParams c,
                                                             DeviceBoundaries b, float relaxation_dt, float dt,
                                                             DeviceTotals* totals) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  const bool all_fresh = lists_fresh_counted(totals, c);
  ContactTally t;
  if (i < p.n) {
    const float3 x = relaxed_position(p, g, c, b, relaxation_dt, totals, all_fresh, i);
    t = velocity_and_contact(p, g, c, b, dt, totals, i, x, totals->marks_stamp + 1);
  }
  add_contact_tally(totals, t, &totals->relaxed_drift2_bits);
}

// The kernels, each body without bounds and as the wide build.
__global__ void viscosity_and_predict_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, float dt,
                                             DeviceTotals* totals, SortKeys keys) {
  begin_pass();
  viscosity_and_predict_body(p, g, c, dt, totals, keys);
}
__global__ void __launch_bounds__(kBlock, kWideBlocks)
    viscosity_and_predict_wide_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, float dt, DeviceTotals* totals,
                                      SortKeys keys) {
  begin_pass();
  viscosity_and_predict_body(p, g, c, dt, totals, keys);
}
template <bool MakeLists>
__global__ void densities_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b,
                                 DeviceTotals* totals) {
  begin_pass();
  densities_body<MakeLists, kStagedSlots>(p, g, c, b, totals);
}
template <bool MakeLists>
__global__ void __launch_bounds__(kBlock, kWideBlocks)
    densities_wide_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b, DeviceTotals* totals) {
  begin_pass();
  densities_body<MakeLists, kWideStagedSlots>(p, g, c, b, totals);
}
__global__ void relaxation_displacements_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b,
                                                float dt, DeviceTotals* totals) {
  begin_pass();
  relaxation_displacements_body(p, g, c, b, dt, totals);
}
__global__ void __launch_bounds__(kBlock, kRelaxationWideBlocks)
    relaxation_displacements_wide_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b, float dt,
                                         DeviceTotals* totals) {
  begin_pass();
  relaxation_displacements_body(p, g, c, b, dt, totals);
}

__global__ void relaxation_and_contacts_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b,
                                              float relaxation_dt, float dt, DeviceTotals* totals) {
  begin_pass();
  relaxation_and_contacts_body(p, g, c, b, relaxation_dt, dt, totals);
}
__global__ void __launch_bounds__(kBlock, kRelaxationWideBlocks)
    relaxation_and_contacts_wide_kernel(DeviceParticles p, DeviceGrid g, DeviceParams c, DeviceBoundaries b,
                                        float relaxation_dt, float dt, DeviceTotals* totals) {
  begin_pass();
  relaxation_and_contacts_body(p, g, c, b, relaxation_dt, dt, totals);
}

__global__ void start_lists_kernel(DeviceTotals* totals, DeviceParams c) {
  begin_pass();
  // drift2 is still how far the last substep took the particles from the last lists.
  totals->list_margin = c.list_margin;
  totals->speed2_bits = 0;  // relaxation_and_contacts takes the substep's top speed
  totals->drift2_bits = 0;
  totals->relaxed_drift2_bits = 0;
}

__global__ void fold_relaxed_drift_kernel(DeviceTotals* totals) {
  begin_pass();
  // The lists are judged by where the particles are now: the last pass's motion from them, and its marks.
  totals->drift2_bits = totals->relaxed_drift2_bits;
  totals->relaxed_drift2_bits = 0;
  ++totals->marks_stamp;
}

}  // namespace

void viscosity_and_predict(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c, float dt,
                           DeviceTotals* totals, SortKeys keys, cudaStream_t stream) {
  if (wide_scene(p.n, c)) {
    viscosity_and_predict_wide_kernel<<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, dt, totals, keys);
  } else {
    viscosity_and_predict_kernel<<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, dt, totals, keys);
  }
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

void densities(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c, const DeviceBoundaries& b,
               DeviceTotals* totals, bool make_lists, cudaStream_t stream) {
  const bool w = wide_scene(p.n, c);
  if (make_lists && w) {
    densities_wide_kernel<true><<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, totals);
  } else if (make_lists) {
    densities_kernel<true><<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, totals);
  } else if (w) {
    densities_wide_kernel<false><<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, totals);
  } else {
    densities_kernel<false><<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, totals);
  }
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

void relaxation_displacements(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                              const DeviceBoundaries& b, float dt, DeviceTotals* totals, cudaStream_t stream) {
  if (wide_scene(p.n, c)) {
    relaxation_displacements_wide_kernel<<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, dt, totals);
  } else {
    relaxation_displacements_kernel<<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, dt, totals);
  }
  ARFLUID_CUDA_CHECK(cudaGetLastError());
}

void relaxation_and_contacts(const DeviceParticles& p, const DeviceGrid& g, const DeviceParams& c,
                             const DeviceBoundaries& b, float relaxation_dt, float dt, DeviceTotals* totals,
                             cudaStream_t stream) {
  if (wide_scene(p.n, c)) {
    relaxation_and_contacts_wide_kernel<<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, relaxation_dt, dt, totals);
  } else {
    relaxation_and_contacts_kernel<<<blocks(p.n), kBlock, 0, stream>>>(p, g, c, b, relaxation_dt, dt, totals);
  }
  ARFLUID_CUDA_CHECK(cudaGetLastError());
  fold_relaxed_drift(totals, c, stream);
}

bool programmatic_launch_available() {
  int device = 0, major = 0;
  ARFLUID_CUDA_CHECK(cudaGetDevice(&device));
  ARFLUID_CUDA_CHECK(cudaDeviceGetAttribute(&major, cudaDevAttrComputeCapabilityMajor, device));
  cudaFuncAttributes attributes{};
  ARFLUID_CUDA_CHECK(cudaFuncGetAttributes(&attributes, fold_relaxed_drift_kernel));
  return major >= 9 && attributes.ptxVersion >= 90;  // begin_pass()'s wait is in the code only from sm_90 on
}

void start_lists(DeviceTotals* totals, const DeviceParams& c, cudaStream_t stream) {
  launch_pass(programmatic(c), start_lists_kernel, 1, 1, stream, totals, c);
}

void fold_relaxed_drift(DeviceTotals* totals, const DeviceParams& c, cudaStream_t stream) {
  launch_pass(programmatic(c), fold_relaxed_drift_kernel, 1, 1, stream, totals);
}

}  // namespace arfluid::cuda::sim
