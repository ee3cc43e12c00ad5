#include "capture/markers.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"
#include "runtime/input_file.hpp"
#include "runtime/file_storage_error.hpp"

namespace arfluid::capture {

namespace {

const std::pair<const char*, int> kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},       {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},     {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},       {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250},     {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},       {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},     {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},       {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250},     {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
    {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
    {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
    {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
};

cv::FileNode required(const cv::FileNode& parent, const char* key, const std::string& path, const std::string& where) {
  cv::FileNode n = parent[key];
  if (n.empty()) throw InputError(path, "missing key '" + where + key + "'");
  return n;
}

double positive_real(const cv::FileNode& parent, const char* key, const std::string& path, const std::string& where) {
  cv::FileNode n = required(parent, key, path, where);
  if (!n.isReal() && !n.isInt()) throw InputError(path, "'" + where + key + "' must be a number");
  const double v = static_cast<double>(n);
  if (!(v > 0 && v <= 10)) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", std::isnan(v) ? std::fabs(v) : v);
    throw InputError(path, "'" + where + key + "' must be a length above 0 and at most 10 m, got " + got);
  }
  return v;
}

int integer(const cv::FileNode& parent, const char* key, const std::string& path, const std::string& where) {
  cv::FileNode n = required(parent, key, path, where);
  if (!n.isInt()) throw InputError(path, "'" + where + key + "' must be an integer");
  return static_cast<int>(n);
}

}  // namespace

cv::Ptr<cv::aruco::Dictionary> dictionary_by_name(const std::string& name, const std::string& source) {
  for (const auto& [n, id] : kDictionaries)
    if (name == n) return cv::aruco::getPredefinedDictionary(id);
  throw InputError(source, "unknown dictionary '" + name + "' (expected an OpenCV name such as DICT_4X4_50)");
}

std::array<cv::Point3f, 4> MarkerLayout::world_corners(int index) const {
  const WorldBoardLayout& b = world_board;
  const int row = index / b.markers_x, col = index % b.markers_x;
  const double pitch = b.marker_length + b.marker_separation;
  const float x0 = static_cast<float>(-0.5 * b.width() + col * pitch);
  const float y0 = static_cast<float>(0.5 * b.height() - row * pitch);
  const float L = static_cast<float>(b.marker_length);
  return {cv::Point3f(x0, y0, 0), cv::Point3f(x0 + L, y0, 0), cv::Point3f(x0 + L, y0 - L, 0),
          cv::Point3f(x0, y0 - L, 0)};
}

std::array<cv::Point3f, 4> MarkerLayout::tool_corners() const {
  const float h = static_cast<float>(0.5 * tool.marker_length);
  return {cv::Point3f(-h, h, 0), cv::Point3f(h, h, 0), cv::Point3f(h, -h, 0), cv::Point3f(-h, -h, 0)};
}

int MarkerLayout::board_index(int id) const {
  const int i = id - world_board.first_id;
  return (i >= 0 && i < world_board.marker_count()) ? i : -1;
}

MarkerLayout default_marker_layout() {
  MarkerLayout m;
  m.dictionary = dictionary_by_name(m.dictionary_name, "default markers");
  return m;
}

MarkerLayout load_markers(const std::string& path) {
  check_input_file(path, "markers file");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw InputError(path, "cannot open markers file");
  } catch (const cv::Exception& e) {
    throw InputError(path, "malformed markers file (" + file_storage_error(e) + ")");
  }
  MarkerLayout m;
  try {
    cv::FileNode d = required(fs.root(), "dictionary", path, "");
    if (!d.isString()) throw InputError(path, "'dictionary' must be a name such as DICT_4X4_50");
    m.dictionary_name = static_cast<std::string>(d);
    m.dictionary = dictionary_by_name(m.dictionary_name, path);
    cv::FileNode b = required(fs.root(), "world_board", path, "");
    if (!b.isMap()) throw InputError(path, "'world_board' must be a map");
    m.world_board.markers_x = integer(b, "markers_x", path, "world_board.");
    m.world_board.markers_y = integer(b, "markers_y", path, "world_board.");
    m.world_board.marker_length = positive_real(b, "marker_length", path, "world_board.");
    m.world_board.marker_separation = positive_real(b, "marker_separation", path, "world_board.");
    m.world_board.first_id = integer(b, "first_id", path, "world_board.");
    cv::FileNode t = required(fs.root(), "tool", path, "");
    if (!t.isMap()) throw InputError(path, "'tool' must be a map");
    m.tool.id = integer(t, "id", path, "tool.");
    m.tool.marker_length = positive_real(t, "marker_length", path, "tool.");
  } catch (const cv::Exception& e) {
    throw InputError(path, "malformed markers file (" + file_storage_error(e) + ")");
  }
  const int codes = m.dictionary->bytesList.rows;
  const WorldBoardLayout& b = m.world_board;
  if (b.markers_x < 1 || b.markers_y < 1 || b.marker_count() < 2)
    throw InputError(path, "'world_board' needs at least 2 markers (markers_x x markers_y)");
  if (b.first_id < 0 || b.first_id + b.marker_count() > codes)
    throw InputError(path, "world board ids " + std::to_string(b.first_id) + ".." +
                               std::to_string(b.first_id + b.marker_count() - 1) + " are outside " +
                               m.dictionary_name + " (" + std::to_string(codes) + " codes)");
  if (m.tool.id < 0 || m.tool.id >= codes)
    throw InputError(path, "'tool.id' " + std::to_string(m.tool.id) + " is outside " + m.dictionary_name);
  if (m.board_index(m.tool.id) >= 0)
    throw InputError(path, "'tool.id' " + std::to_string(m.tool.id) + " is also a world board marker");
  return m;
}

void save_markers(const std::string& path, const MarkerLayout& m) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs << "dictionary" << m.dictionary_name;
  fs << "world_board" << "{";
  fs << "markers_x" << m.world_board.markers_x << "markers_y" << m.world_board.markers_y;
  fs << "marker_length" << m.world_board.marker_length << "marker_separation" << m.world_board.marker_separation;
  fs << "first_id" << m.world_board.first_id << "}";
  fs << "tool" << "{" << "id" << m.tool.id << "marker_length" << m.tool.marker_length << "}";
  write_file_atomically(path, fs.releaseAndGetString(), "the markers file");
}

}  // namespace arfluid::capture
