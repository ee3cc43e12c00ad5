// Surface tension of a given σ (N/m): the continuum surface force of
// Brackbill, Kothe & Zemach 1992 ("A continuum method for modeling surface
// tension", J. Comput. Phys. 100), on particles as in Morris 2000 (SPH), with
// the curvature normalised over the neighbours that carry a normal (after the
// reproducing divergence of Adami, Hu & Adams 2010); adhesion to walls from
// the contact angle by Young–Dupré. README.md, "Surface tension and adhesion".
//
// Colour gradient (poly6-shaped weights, Müller et al. 2003), in the density pass:
//   G_i = (1/h) Σ_j u_ij² (x_j − x_i),  u = 1 − r²/h²,  n̂_i = G_i/|G_i| (inward),
// zero in the interior of any centro-symmetric arrangement, |G| ≈ 0.9 at a
// flat surface. A particle is a surface particle by the weight
//   ω_i = clamp((|G_i| − g₀)/g₀, 0, 1),  g₀ = 0.2,
// which leaves the interior (|G| of lattice noise, a few 0.01) without force.
// Curvature, in the displacement pass, over neighbours j with ω_j > 0:
//   κ_i = −∇·n̂ = −2 Σ_j f_ij (n̂_j − n̂_i)·d_ij / Σ_j f_ij (r² − (d_ij·n̂_i)²),
//   f_ij = ω_j (1 − q)²,  d_ij = x_j − x_i,
// exact for the normal field of a sphere whatever the neighbours' layout
// (the denominator is that field's Σ f (A d)·d R); the denominator is floored
// at 1.5 s² (a particle with few surface neighbours is not given a
// curvature from them) and |κ| ≤ 1/h (the kernel resolves no sharper bend).
// Force: the pressure jump σκ across the surface, spread over the surface
// layer by |G| (∫|∇c| across a surface = 1):
//   a_i = σ κ_i n̂_i ω_i |G_i| / (S ρ_m s),  S = Σ_layers ω |G| of a flat
// (001) lattice surface (per column of particles, area s² and mass ρ_m s³),
// so a flat surface carries σ per unit length of its edge at any spacing.
// CSF is not a pair force: momentum is conserved only as far as ∮ κ n̂ dA = 0
// is resolved.
//
// Adhesion: each particle within h of a wall lowers the energy by the work
// of adhesion W_a = σ (1 + cos θ) per wetted area, E = −W_a s² Σ ψ(d),
// ψ(d) = (3 s/h)(1 − d/h)² (whose (1/s³) ∫₀^h ψ dd = 1/s²: one wetted area s²
// per column of liquid), a pull toward the wall
//   a = (6 σ (1 + cos θ) / (ρ_m h²)) (1 − d/h).
// The walls' virtual liquid does not enter G, so without adhesion a
// liquid meets a wall as a free surface (θ = 180°).
#pragma once

#include <algorithm>
#include <cmath>

namespace arfluid::sim::csf {

// g₀ of the surface weight, and the curvature's denominator floor (in s²).
inline constexpr float kSurfaceGradient = 0.2f;
inline constexpr float kMinCurvatureSupport = 1.5f;

inline float surface_weight(float g) { return std::clamp((g - kSurfaceGradient) / kSurfaceGradient, 0.0f, 1.0f); }

// S = Σ_layers ω |G| of a flat (001) surface of the simple cubic lattice of spacing s.
inline double flat_surface_gradient(double s, double h) {
  const int m = static_cast<int>(std::ceil(h / s)) + 1;
  double sum = 0;
  for (int layer = 0; layer <= m; ++layer) {
    double gz = 0;  // along the inward normal; neighbours at depth (layer + k) s ≥ 0
    for (int k = -layer; k <= m; ++k) {
      for (int j = -m; j <= m; ++j) {
        for (int i = -m; i <= m; ++i) {
          const double x = i * s, y = j * s, z = k * s, r2 = x * x + y * y + z * z;
          if (r2 >= h * h || r2 == 0) continue;
          const double u = 1.0 - r2 / (h * h);
          gz += u * u * z / h;
        }
      }
    }
    sum += surface_weight(static_cast<float>(gz)) * gz;
  }
  return sum;
}

// σ / (S ρ_m s): the CSF acceleration per unit κ ω |G| (m²/s² per m of curvature... m/s² · m).
inline double force_coefficient(double sigma, double mass_density, double s, double h) {
  if (!(sigma > 0)) return 0;
  return sigma / (flat_surface_gradient(s, h) * mass_density * s);
}

// 1 + cos θ (θ in degrees): W_a / σ.
inline float adhesion_of_contact_angle(float degrees) { return 1.0f + std::cos(degrees * 3.14159265358979f / 180.0f); }

// 6 σ / (ρ_m h²): the adhesion's pull per unit (1 + cos θ)(1 − d/h).
inline double adhesion_acceleration(double sigma, double mass_density, double h) { return 6.0 * sigma / (mass_density * h * h); }

}  // namespace arfluid::sim::csf
