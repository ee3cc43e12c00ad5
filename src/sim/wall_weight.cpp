// Precomputation of the Harada 2007 wall weight tables (see wall_weight.hpp).
#include "sim/wall_weight.hpp"

#include <cmath>
#include <stdexcept>

namespace arfluid::sim {

namespace {

// The four sums of one table entry, over wall particles at distance r whose
// offset along the wall normal (the push direction) is `along`.
struct WallSums {
  double z = 0, zn = 0, g = 0, gn = 0;
  void add(double r, double along, double h) {
    if (r >= h) return;
    const double w = 1.0 - r / h;
    z += w * w;
    zn += w * w * w;
    g += w * along / r;
    gn += w * w * along / r;
  }
  WallSample sample() const {
    return {static_cast<float>(z), static_cast<float>(zn), static_cast<float>(g), static_cast<float>(gn)};
  }
};

}  // namespace

WallWeight::WallWeight(float spacing, float h, int samples) : h_(h), samples_(samples) {
  if (!(spacing > 0.0f) || !(h > 0.0f) || samples < 2) throw std::invalid_argument("WallWeight: needs spacing, h > 0");
  inv_step_ = static_cast<float>(samples - 1) / h;
  table_.resize(samples);
  const double s = spacing, hd = h;
  const int m = static_cast<int>(std::ceil(hd / s)) + 1;
  for (int k = 0; k < samples; ++k) {
    const double d = hd * k / (samples - 1);
    WallSums sums;
    for (int layer = 0;; ++layer) {
      const double dz = d + (layer + 0.5) * s;  // particle height above wall particle
      if (dz >= hd) break;
      for (int a = -m; a <= m; ++a) {
        for (int b = -m; b <= m; ++b) sums.add(std::sqrt(a * a * s * s + b * b * s * s + dz * dz), dz, hd);
      }
    }
    table_[k] = sums.sample();
  }
  edge_inv_step_ = static_cast<float>(kEdgeSamples - 1) / h;
  edge_.resize(kEdgeSamples * kEdgeSamples);
  for (int ka = 0; ka < kEdgeSamples; ++ka) {
    for (int kb = 0; kb < kEdgeSamples; ++kb) {
      const double da = hd * ka / (kEdgeSamples - 1), db = hd * kb / (kEdgeSamples - 1);
      WallSums sums;
      for (int la = 0; da + (la + 0.5) * s < hd; ++la) {
        const double ra = da + (la + 0.5) * s;
        for (int lb = 0; db + (lb + 0.5) * s < hd; ++lb) {
          const double rb = db + (lb + 0.5) * s;
          for (int c = -m; c <= m; ++c) sums.add(std::sqrt(ra * ra + rb * rb + c * c * s * s), ra, hd);
        }
      }
      edge_[ka * kEdgeSamples + kb] = sums.sample();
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
        out.second_moment += w * w * r;
      }
    }
  }
  return out;
}

}  // namespace arfluid::sim
