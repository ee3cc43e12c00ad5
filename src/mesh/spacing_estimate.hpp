// The particle spacing of a particle set whose scene is unknown: the median
// distance from a particle to its nearest neighbour. On the sim's initial
// lattice that is the spacing itself; a liquid at rest stays within a few
// percent of it. Used by `arfluid mesh` without --scene.
#pragma once

#include <span>

#include <Eigen/Core>

namespace arfluid::mesh {

// Throws std::invalid_argument with fewer than two distinct positions.
float estimate_particle_spacing(std::span<const Eigen::Vector3f> positions);

}  // namespace arfluid::mesh
