// The scene tree's comparison and text form (see scene_tree.hpp).
#include "sim/scene_tree.hpp"

#include <cmath>
#include <cstdio>

namespace arfluid::sim {

bool SceneNode::operator==(const SceneNode& o) const {
  if (kind != o.kind || text != o.text || entries != o.entries || items != o.items) return false;
  return number == o.number || (std::isnan(number) && std::isnan(o.number));
}

std::string describe(const SceneNode& node, int indent) {
  const std::string pad(static_cast<size_t>(indent), ' ');
  char buf[40];
  switch (node.kind) {
    case SceneNode::Kind::none:
      return pad + "(none)\n";
    case SceneNode::Kind::integer:
    case SceneNode::Kind::real:
      std::snprintf(buf, sizeof buf, "%s %.17g", node.kind == SceneNode::Kind::integer ? "int" : "real", node.number);
      return pad + buf + "\n";
    case SceneNode::Kind::string:
      return pad + "string '" + node.text + "'\n";
    case SceneNode::Kind::map: {
      std::string s = pad + "map\n";
      for (const auto& [k, v] : node.entries) s += pad + "  " + k + ":\n" + describe(v, indent + 4);
      return s;
    }
    case SceneNode::Kind::seq: {
      std::string s = pad + "seq\n";
      for (const SceneNode& v : node.items) s += describe(v, indent + 2);
      return s;
    }
  }
  return pad + "?\n";
}

}  // namespace arfluid::sim
