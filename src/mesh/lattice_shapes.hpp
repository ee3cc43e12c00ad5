// Particles on a cubic lattice filling a shape: the test and benchmark liquids
// (a ball, two drops, a sheet, a block), laid out the way a scene's blocks are.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

namespace arfluid::mesh {

// Lattice points lo + spacing * (i, j, k) inside [lo, hi] for which inside(p) holds.
std::vector<Eigen::Vector3f> lattice_fill(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, float spacing,
                                          const std::function<bool(const Eigen::Vector3f&)>& inside);

// Lattice points of spacing s centred on `centre` within `radius` of it.
std::vector<Eigen::Vector3f> lattice_ball(const Eigen::Vector3f& centre, float radius, float spacing);

}  // namespace arfluid::mesh
