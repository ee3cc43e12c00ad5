// The markers file: the shipped default, geometry in the world frame of
// docs/design.md (checked against OpenCV's own drawing and detection), bad files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "capture/marker_sheet.hpp"
#include "capture/markers.hpp"
#include "runtime/errors.hpp"

using namespace arfluid;
using namespace arfluid::capture;

namespace {

std::string root() { return std::getenv("ARFLUID_SOURCE_DIR") ? std::getenv("ARFLUID_SOURCE_DIR") : "."; }

std::string markers_error(const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("arfluid_markers_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << text;
  try {
    load_markers(p.string());
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(p.string()), std::string::npos) << what;
    return what;
  }
  return "";
}

const char* kGood =
    "%YAML:1.0\ndictionary: DICT_4X4_50\nworld_board:\n  markers_x: 4\n  markers_y: 3\n  marker_length: 0.05\n"
    "  marker_separation: 0.01\n  first_id: 0\ntool:\n  id: 30\n  marker_length: 0.05\n";

}  // namespace

TEST(Markers, ShippedDefaultMatchesBuiltIn) {
  const MarkerLayout m = load_markers(root() + "/calib/markers.yaml");
  const MarkerLayout d = default_marker_layout();
  EXPECT_EQ(m.dictionary_name, d.dictionary_name);
  EXPECT_EQ(m.world_board.markers_x, d.world_board.markers_x);
  EXPECT_EQ(m.world_board.markers_y, d.world_board.markers_y);
  EXPECT_DOUBLE_EQ(m.world_board.marker_length, d.world_board.marker_length);
  EXPECT_DOUBLE_EQ(m.world_board.marker_separation, d.world_board.marker_separation);
  EXPECT_EQ(m.tool.id, d.tool.id);
  EXPECT_DOUBLE_EQ(m.tool.marker_length, d.tool.marker_length);
}

TEST(Markers, WorldFrameIsCentredYUpAndMatchesOpenCVsBoard) {
  const MarkerLayout m = default_marker_layout();
  const auto& b = m.world_board;
  // Centre of the marker area at the origin; first id top-left (x < 0, y > 0).
  const auto first = m.world_corners(0), last = m.world_corners(b.marker_count() - 1);
  EXPECT_NEAR(first[0].x, -0.5 * b.width(), 1e-6);
  EXPECT_NEAR(first[0].y, 0.5 * b.height(), 1e-6);
  EXPECT_NEAR(last[2].x, 0.5 * b.width(), 1e-6);
  EXPECT_NEAR(last[2].y, -0.5 * b.height(), 1e-6);
  // Against OpenCV 4.6's GridBoard frame (top-left origin, y down): world =
  // (xb - W/2, H/2 - yb).
  auto grid = cv::aruco::GridBoard::create(b.markers_x, b.markers_y, static_cast<float>(b.marker_length),
                                           static_cast<float>(b.marker_separation), m.dictionary, b.first_id);
  for (int i = 0; i < b.marker_count(); ++i) {
    const auto w = m.world_corners(i);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(w[k].x, grid->objPoints[i][k].x - 0.5 * b.width(), 1e-6);
      EXPECT_NEAR(w[k].y, 0.5 * b.height() - grid->objPoints[i][k].y, 1e-6);
    }
  }
  // GridBoard::draw puts the first id at the top-left, as docs/design.md says.
  cv::Mat drawn;
  grid->draw(cv::Size(800, 600), drawn, 40, 1);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(drawn, m.dictionary, corners, ids);
  ASSERT_EQ(ids.size(), static_cast<size_t>(b.marker_count()));
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] != b.first_id) continue;
    EXPECT_LT(corners[i][0].x, 200);
    EXPECT_LT(corners[i][0].y, 200);
  }
}

TEST(Markers, BadFilesNameTheKeyOrValue) {
  EXPECT_EQ(markers_error(kGood), "");
  std::string s = kGood;
  EXPECT_NE(markers_error(std::string(s).replace(s.find("DICT_4X4_50"), 11, "DICT_9X9_7")).find("unknown dictionary 'DICT_9X9_7'"),
            std::string::npos);
  EXPECT_NE(markers_error(std::string(s).replace(s.find("id: 30"), 6, "id: 3")).find("also a world board marker"),
            std::string::npos);
  EXPECT_NE(markers_error(std::string(s).replace(s.find("0.01"), 4, "-0.1")).find("world_board.marker_separation"),
            std::string::npos);
  EXPECT_NE(markers_error(std::string(s).replace(s.find("first_id: 0"), 11, "first_id: 45")).find("outside DICT_4X4_50"),
            std::string::npos);
  EXPECT_NE(markers_error("%YAML:1.0\ndictionary: DICT_4X4_50\n").find("missing key 'world_board'"), std::string::npos);
}

TEST(Markers, SheetsHoldDetectableMarkersAtPrintedSize) {
  const MarkerLayout m = default_marker_layout();
  const double dpi = 150;
  const MarkerSheets sheets = marker_sheets(m, dpi);
  // The default board's page fits A4 landscape (297 x 210 mm).
  EXPECT_LE(sheets.board.cols / dpi * 25.4, 297.0);
  EXPECT_LE(sheets.board.rows / dpi * 25.4, 210.0);
  for (const cv::Mat* sheet : {&sheets.board, &sheets.tool}) {
    std::vector<int> ids;
    std::vector<std::vector<cv::Point2f>> corners;
    cv::aruco::detectMarkers(*sheet, m.dictionary, corners, ids);
    EXPECT_EQ(ids.size(), sheet == &sheets.board ? static_cast<size_t>(m.world_board.marker_count()) : 1u);
    for (size_t i = 0; i < ids.size(); ++i) {
      const double side_px = cv::norm(corners[i][1] - corners[i][0]);
      const double length = ids[i] == m.tool.id ? m.tool.marker_length : m.world_board.marker_length;
      EXPECT_NEAR(side_px, length / 0.0254 * dpi, 2.0) << "id " << ids[i];
    }
  }
}
