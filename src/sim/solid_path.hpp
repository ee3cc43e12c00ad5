// Scripted solid motion for headless runs: the `path` keyframes of a solid.
//
// Position is interpolated linearly and rotation by slerp between the two
// keyframes around t; before the first and after the last the pose is held.
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "sim/scene.hpp"

namespace arfluid::sim {

// T_world_solid of a solid at time t_s: from its path, or its held pose when it has none.
Eigen::Isometry3f pose_at(const SolidDesc& solid, double t_s);

}  // namespace arfluid::sim
