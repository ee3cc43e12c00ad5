// read_scene_tree by OpenCV's FileStorage (builds with OpenCV; see scene_tree.hpp).
#include <string>

#include <opencv2/core.hpp>

#include "runtime/errors.hpp"
#include "runtime/file_storage_error.hpp"
#include "sim/scene_tree.hpp"

namespace arfluid::sim {

namespace {

SceneNode to_tree(const cv::FileNode& n) {
  SceneNode t;
  if (n.isMap() || n.isSeq()) {
    t.kind = n.isMap() ? SceneNode::Kind::map : SceneNode::Kind::seq;
    // Through the children, not by key: a key given twice stays twice.
    for (cv::FileNodeIterator it = n.begin(); it != n.end(); ++it) {
      const cv::FileNode child = *it;
      if (n.isMap()) {
        t.entries.emplace_back(child.name(), to_tree(child));
      } else {
        t.items.push_back(to_tree(child));
      }
    }
  } else if (n.isInt()) {
    t.kind = SceneNode::Kind::integer;
    t.number = static_cast<int>(n);
  } else if (n.isReal()) {
    t.kind = SceneNode::Kind::real;
    t.number = static_cast<double>(n);
  } else if (n.isString()) {
    t.kind = SceneNode::Kind::string;
    t.text = static_cast<std::string>(n);
  }
  return t;
}

}  // namespace

SceneNode read_scene_tree(const std::string& path) {
  try {
    cv::FileStorage fs;
    if (!fs.open(path, cv::FileStorage::READ)) throw InputError(path, "cannot open or parse the scene file");
    return to_tree(fs.root());
  } catch (const cv::Exception& e) {
    throw InputError(path, "malformed scene file: " + file_storage_error(e));
  }
}

}  // namespace arfluid::sim
