// Lattice-filled shapes (see lattice_shapes.hpp).
#include "mesh/lattice_shapes.hpp"

#include <cmath>

namespace arfluid::mesh {

std::vector<Eigen::Vector3f> lattice_fill(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, float spacing,
                                          const std::function<bool(const Eigen::Vector3f&)>& inside) {
  std::vector<Eigen::Vector3f> points;
  Eigen::Vector3i n;
  for (int a = 0; a < 3; ++a) n[a] = static_cast<int>(std::floor((hi[a] - lo[a]) / spacing + 1e-4f)) + 1;
  for (int k = 0; k < n.z(); ++k) {
    for (int j = 0; j < n.y(); ++j) {
      for (int i = 0; i < n.x(); ++i) {
        const Eigen::Vector3f p = lo + spacing * Eigen::Vector3f(i, j, k);
        if (inside(p)) points.push_back(p);
      }
    }
  }
  return points;
}

std::vector<Eigen::Vector3f> lattice_ball(const Eigen::Vector3f& centre, float radius, float spacing) {
  const float steps = std::floor(radius / spacing);
  const Eigen::Vector3f half = Eigen::Vector3f::Constant(steps * spacing);
  return lattice_fill(centre - half, centre + half, spacing,
                      [&](const Eigen::Vector3f& p) { return (p - centre).norm() <= radius; });
}

}  // namespace arfluid::mesh
