// Scene files (docs/formats.md, "Scene"): OpenCV FileStorage YAML into SceneDesc.
//
// Part of the `arfluid_scene` library, built where OpenCV exists, so the core
// (`arfluid_sim`) stays free of it. Unknown keys, wrong types, malformed YAML and
// impossible values all throw InputError naming the file and the key.
#pragma once

#include <string>

#include "sim/scene.hpp"

namespace arfluid::sim {

SceneDesc load_scene(const std::string& path);

}  // namespace arfluid::sim
