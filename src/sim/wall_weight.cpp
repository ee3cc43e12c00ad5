// Precomputation of the Harada 2007 wall weight tables (see wall_weight.hpp).
#include "sim/wall_weight.hpp"

#include <cmath>
#include <stdexcept>

namespace arfluid::sim {

WallWeight::WallWeight(float spacing, float h, int samples) : h_(h), samples_(samples) {
  if (!(spacing > 0.0f) || !(h > 0.0f) || samples < 2) throw std::invalid_argument("WallWeight: needs spacing, h > 0");
  inv_step_ = static_cast<float>(samples - 1) / h;
  table_.resize(samples);
  const double s = spacing, hd = h;
  const int m = static_cast<int>(std::ceil(hd / s)) + 1;
  for (int k = 0; k < samples; ++k) {
    const double d = hd * k / (samples - 1);
    double z = 0, zn = 0, g = 0, gn = 0;
    for (int layer = 0;; ++layer) {
      const double dz = d + (layer + 0.5) * s;  // particle height above wall particle
      if (dz >= hd) break;
      for (int a = -m; a <= m; ++a) {
        for (int b = -m; b <= m; ++b) {
          const double r = std::sqrt(a * a * s * s + b * b * s * s + dz * dz);
          if (r >= hd) continue;
          const double w = 1.0 - r / hd;
          z += w * w;
          zn += w * w * w;
          g += w * dz / r;
          gn += w * w * dz / r;
        }
      }
    }
    table_[k] = {static_cast<float>(z), static_cast<float>(zn), static_cast<float>(g), static_cast<float>(gn)};
  }
  edge_inv_step_ = static_cast<float>(kEdgeSamples - 1) / h;
  edge_.resize(kEdgeSamples * kEdgeSamples);
  for (int ka = 0; ka < kEdgeSamples; ++ka) {
    for (int kb = 0; kb < kEdgeSamples; ++kb) {
      const double da = hd * ka / (kEdgeSamples - 1), db = hd * kb / (kEdgeSamples - 1);
      double z = 0, zn = 0, g = 0, gn = 0;
      for (int la = 0; da + (la + 0.5) * s < hd; ++la) {
        const double ra = da + (la + 0.5) * s;
        for (int lb = 0; db + (lb + 0.5) * s < hd; ++lb) {
          const double rb = db + (lb + 0.5) * s;
          for (int c = -m; c <= m; ++c) {
            const double r = std::sqrt(ra * ra + rb * rb + c * c * s * s);
            if (r >= hd) continue;
            const double w = 1.0 - r / hd;
            z += w * w;
            zn += w * w * w;
            g += w * ra / r;
            gn += w * w * ra / r;
          }
        }
      }
      edge_[ka * kEdgeSamples + kb] = {static_cast<float>(z), static_cast<float>(zn), static_cast<float>(g), static_cast<float>(gn)};
    }
  }
}

LatticeDensity lattice_density(float spacing, float h) {
  LatticeDensity out;
  const double s = spacing, hd = h;
  const int m = static_cast<int>(std::ceil(hd / s)) + 1;
  for (int a = -m; a <= m; ++a) {
    for (int b = -m; b <= m; ++b) {
      for (int c = -m; c <= m; ++c) {
        if (a == 0 && b == 0 && c == 0) continue;
        const double r = s * std::sqrt(double(a * a + b * b + c * c));
        if (r >= hd) continue;
        const double w = 1.0 - r / hd;
        out.density += w * w;
        out.near_density += w * w * w;
        out.first_moment += w * r;
      }
    }
  }
  return out;
}

}  // namespace arfluid::sim
