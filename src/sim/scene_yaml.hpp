// The scene loader's own YAML reader, for builds without OpenCV (core-only
// builds on GPU machines): the part of YAML that scene files use, read into
// the same tree that OpenCV's FileStorage gives (scene_tree.hpp).
//
// What it reads: an optional `%YAML:1.0` directive and `---`; comments (#);
// block maps (`key: value`, nested by indentation) and block sequences
// (`- item`, including `- key: value` maps); flow maps `{ a: 1, b: [1, 2] }`
// and flow sequences, which may span lines; plain and quoted scalars. A plain
// scalar is an integer (`12`, `-3`), a real (`0.01`, `1.`, `.5`, `1e-6`,
// `.nan`, `.inf`, `-.inf`) or else a string (`sphere`, `true`).
// Anything else (tabs in indentation, unclosed brackets, a key without ':',
// control characters) throws YamlError, "line N: what".
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include "sim/scene_tree.hpp"

namespace arfluid::sim {

struct YamlError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The document's root: a map, or an empty node for a file without content.
SceneNode parse_scene_yaml(std::string_view text);

}  // namespace arfluid::sim
