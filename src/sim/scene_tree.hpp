// A scene file as read, before its keys mean anything: maps, sequences and
// scalars. The scene loader (scene_file.cpp) checks and converts this tree,
// whichever parser made it: OpenCV's FileStorage where the build has OpenCV
// (scene_tree_opencv.cpp), else the loader's own reader of the YAML that
// scene files use (scene_yaml.hpp). The two give the same tree for every scene
// (sim_scene_file_test compares them).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace arfluid::sim {

struct SceneNode {
  enum class Kind { none, map, seq, integer, real, string };
  Kind kind = Kind::none;
  double number = 0;  // integer and real
  std::string text;   // string
  std::vector<std::pair<std::string, SceneNode>> entries;  // map, in file order (a key given twice kept twice)
  std::vector<SceneNode> items;                            // seq

  bool empty() const { return kind == Kind::none; }
  bool is_map() const { return kind == Kind::map; }
  bool is_seq() const { return kind == Kind::seq; }
  bool is_int() const { return kind == Kind::integer; }
  bool is_real() const { return kind == Kind::real; }
  bool is_string() const { return kind == Kind::string; }
  size_t size() const { return kind == Kind::map ? entries.size() : kind == Kind::seq ? items.size() : 0; }

  // The first entry of that key, or an empty node (also when this is no map).
  const SceneNode& operator[](std::string_view key) const {
    for (const auto& [k, v] : entries)
      if (k == key) return v;
    return none();
  }
  // Item i of a sequence, or an empty node.
  const SceneNode& operator[](size_t i) const { return i < items.size() ? items[i] : none(); }

  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const auto& e : entries) k.push_back(e.first);
    return k;
  }

  // Same kinds, keys and values all the way down; a NaN equals a NaN.
  bool operator==(const SceneNode& other) const;

 private:
  static const SceneNode& none() {
    static const SceneNode empty_node;
    return empty_node;
  }
};

// The tree of the scene file at `path`: by FileStorage where the build has
// OpenCV (scene_read_opencv.cpp), else by parse_scene_yaml (scene_read_yaml.cpp).
// A file neither can read throws InputError: "malformed scene file: line N: ...".
SceneNode read_scene_tree(const std::string& path);

// The tree as indented text ("map", "  key: real 0.01", ...), for test messages.
std::string describe(const SceneNode& node, int indent = 0);

}  // namespace arfluid::sim
