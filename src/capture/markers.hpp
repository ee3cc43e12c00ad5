// The markers file: which ArUco dictionary, the world board's grid and the tool
// marker, at their printed metric sizes (docs/formats.md, "Markers").
//
// Geometry is given here once, in the frames of docs/design.md, so that the
// synthetic camera that draws the markers and the tracker that measures them
// agree by construction. World frame: origin at the centre of the board's
// marker area, x right, y up as the board is drawn (first id top-left, ids
// along rows, rows downward), z out of the face. OpenCV 4.6's own GridBoard
// frame has its origin at the top-left marker corner, y down, z into the board;
// a board point (xb, yb, 0) is the world point (xb - W/2, H/2 - yb, 0), i.e.
// T_world_board = [diag(1,-1,-1) | (-W/2, H/2, 0)]. Tool frame: marker centre,
// x right, y up as drawn, z out of the face (OpenCV's single-marker frame).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

namespace arfluid::capture {

struct WorldBoardLayout {
  int markers_x = 4;
  int markers_y = 3;
  double marker_length = 0.05;      // m
  double marker_separation = 0.01;  // m
  int first_id = 0;

  int marker_count() const { return markers_x * markers_y; }
  double width() const { return markers_x * marker_length + (markers_x - 1) * marker_separation; }
  double height() const { return markers_y * marker_length + (markers_y - 1) * marker_separation; }
};

struct ToolMarkerLayout {
  int id = 30;
  double marker_length = 0.05;  // m
};

struct MarkerLayout {
  std::string dictionary_name = "DICT_4X4_50";
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  WorldBoardLayout world_board;
  ToolMarkerLayout tool;

  // The four corners of board marker `index` (row-major from the top-left as
  // drawn) in the world frame, in ArUco's corner order: top-left, top-right,
  // bottom-right, bottom-left as drawn (clockwise seen from +z).
  std::array<cv::Point3f, 4> world_corners(int index) const;
  // The tool marker's four corners in the tool frame, same order.
  std::array<cv::Point3f, 4> tool_corners() const;
  // Index of a board marker id, or -1 when the id is not on the board.
  int board_index(int id) const;
};

// The default layout (what calib/markers.yaml holds): DICT_4X4_50, a 4x3 board
// of 50 mm markers 10 mm apart with ids 0..11, tool id 30 of 50 mm.
MarkerLayout default_marker_layout();

// Reads a markers file; throws InputError naming the file and the key or value
// at fault (missing file, malformed YAML, unknown dictionary, sizes <= 0, ids
// outside the dictionary, tool id on the board).
MarkerLayout load_markers(const std::string& path);
void save_markers(const std::string& path, const MarkerLayout& layout);

// OpenCV's predefined dictionary for a name such as "DICT_4X4_50"; throws
// InputError naming `source` and the value when the name is unknown.
cv::Ptr<cv::aruco::Dictionary> dictionary_by_name(const std::string& name, const std::string& source);

}  // namespace arfluid::capture
