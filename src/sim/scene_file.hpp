// Scene files (docs/formats.md, "Scene"): OpenCV FileStorage YAML into SceneDesc.
//
// Part of the `arfluid_scene` library: FileStorage reads the file where the
// build has OpenCV, the loader's own YAML reader elsewhere (scene_tree.hpp).
// Unknown keys, wrong types, malformed YAML and impossible values all throw
// InputError naming the file and the key.
#pragma once

#include <string>

#include "sim/scene.hpp"

namespace arfluid::sim {

SceneDesc load_scene(const std::string& path);

// Empty when `particles` fit the solver and this machine (at most 50 million,
// about 1.5 kB each within 80 % of its memory); else the fault with the
// figures: "about 2e+07 particles need about 30 GB; this machine has 25 GB (at
// most 5e+07 particles)". `what` names them ("particles at particle_spacing 0.001 m").
std::string particle_memory_fault(double particles, const std::string& what = "particles");

}  // namespace arfluid::sim
