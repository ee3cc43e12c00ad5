// read_scene_tree by the loader's own YAML reader (builds without OpenCV; see scene_yaml.hpp).
#include <fstream>
#include <sstream>
#include <string>

#include "runtime/errors.hpp"
#include "sim/scene_tree.hpp"
#include "sim/scene_yaml.hpp"

namespace arfluid::sim {

SceneNode read_scene_tree(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (!in || !(text << in.rdbuf())) throw InputError(path, "cannot open or read the scene file");
  try {
    return parse_scene_yaml(text.str());
  } catch (const YamlError& e) {
    throw InputError(path, std::string("malformed scene file: ") + e.what());
  }
}

}  // namespace arfluid::sim
