// Surface tension and adhesion of known strength, as the exact gradient of a
// surface energy (README.md, "Surface tension and adhesion").
//
// A particle at the free surface misses neighbours: its kernel density
// ρ_i = Σ_j (1 − q)² (Clavet's, the walls left out) falls short of the
// interior's ρ0 by the deficit δ_i = 1 − ρ_i/ρ0. The surface energy is
//   E = σ β s² Σ_i φ(δ_i),  φ = 0 below δ_lo, Huber-shaped above
//   (φ′ rises linearly from 0 at δ_lo to 1 at δ_hi, then stays 1),
// β chosen so that a flat (001) surface of the lattice of spacing s costs
// exactly σ per area (β = 1 / Σ_layers φ(δ_layer)). The dead zone below δ_lo
// makes the interior inert: its density fluctuations carry no energy, so the
// surface energy adds no shear rigidity to the liquid. The force is
// F_i = −∂E/∂x_i = (2 σ β s² / (ρ0 h)) Σ_j (φ′_i + φ′_j)(1 − q_ij) r̂_ij
// (toward each neighbour), the form of Clavet's pressure push with the
// negative pressure
//   P_surface,i = −(4 σ β / (ρ0 ρ_m h s)) φ′(δ_i)
// (ρ_m the liquid's mass density, particle mass ρ_m s³): the surface tension
// is a surface-only tension added to P in the density pass, and costs no
// pair loop of its own. Pair by pair it is symmetric (momentum is conserved).
//
// Adhesion: a wall's virtual liquid does not enter δ (the contact area counts
// as free surface, a contact angle of 180°), and each particle near a wall
// lowers the energy by the work of adhesion W_a = σ (1 + cos θ) (Young–Dupré)
// per wetted area: E_adh = −W_a s² Σ_i ψ(d_i), ψ(d) = (3 s/h)(1 − d/h)²,
// whose (1/s³) ∫₀^h ψ dd = 1/s² (one wetted area s² per column of liquid).
// Together they give Young's contact angle θ.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace arfluid::sim::surface_energy {

// The dead zone and the Huber knee of φ, in units of δ (the outer layer of a
// flat lattice surface has δ ≈ 0.4 at h = 2 s, the next ≈ 0.05).
inline constexpr double kDeadZone = 0.1;
inline constexpr double kKnee = 0.3;

// φ′(δ): how much of a surface particle particle i is.
inline float weight(float deficit, float lo, float hi) {
  return std::fmin(std::fmax((deficit - lo) / (hi - lo), 0.0f), 1.0f);
}

// φ(δ), the integral of weight().
inline double energy_of(double deficit, double lo, double hi) {
  if (deficit <= lo) return 0.0;
  if (deficit < hi) return 0.5 * (deficit - lo) * (deficit - lo) / (hi - lo);
  return deficit - 0.5 * (lo + hi);
}

// Σ_layers φ(δ) of a flat (001) surface of the simple cubic lattice of
// spacing s (layer l at depth l s), per lattice column: β = 1 / this.
inline double flat_surface_sum(double s, double h, double lo, double hi) {
  const int m = static_cast<int>(std::ceil(h / s)) + 1;
  double full = 0;
  std::vector<double> by_layer(2 * m + 1, 0.0);  // kernel sum of the lattice layer at offset k − m
  for (int k = -m; k <= m; ++k) {
    for (int j = -m; j <= m; ++j) {
      for (int i = -m; i <= m; ++i) {
        const double r = s * std::sqrt(double(i * i + j * j + k * k));
        if (r >= h || r == 0) continue;
        const double w = 1.0 - r / h;
        by_layer[k + m] += w * w;
        full += w * w;
      }
    }
  }
  double sum = 0;
  for (int layer = 0; layer <= m; ++layer) {
    double rho = 0;
    for (int k = -std::min(layer, m); k <= m; ++k) rho += by_layer[k + m];
    sum += energy_of(1.0 - rho / full, lo, hi);
  }
  return sum;
}

// Σ_layers ω |G| of a flat (001) lattice surface, ω = clamp((|G| − g_min)/g_min, 0, 1).
inline double flat_surface_gradient(double s, double h, double g_min) {
  const int m = static_cast<int>(std::ceil(h / s)) + 1;
  double sum = 0;
  for (int layer = 0; layer <= m; ++layer) {
    double gz = 0;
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
    sum += std::clamp((gz - g_min) / g_min, 0.0, 1.0) * gz;
  }
  return sum;
}

// The surface pressure's magnitude 4 σ β / (ρ0 ρ_m h s); P_surface,i = −this · φ′(δ_i).
inline double surface_pressure(double sigma, double mass_density, double rest_density, double s, double h) {
  if (sigma <= 0) return 0;
  const double beta = 1.0 / flat_surface_sum(s, h, kDeadZone, kKnee);
  return 4.0 * sigma * beta / (rest_density * mass_density * h * s);
}

// Work of adhesion per area over σ, 1 + cos θ (θ in degrees).
inline float adhesion_of_contact_angle(float degrees) { return 1.0f + std::cos(degrees * 3.14159265358979f / 180.0f); }

// The adhesion's acceleration toward a wall at distance d < h, per unit 1 + cos θ and 1 − d/h:
// −∂(−W_a s² ψ(d))/∂x / (ρ_m s³) = (σ (1 + cos θ)/ρ_m)(6/h²)(1 − d/h), toward the wall.
inline double adhesion_acceleration(double sigma, double mass_density, double h) { return 6.0 * sigma / (mass_density * h * h); }

}  // namespace arfluid::sim::surface_energy
