#include "capture/marker_sheet.hpp"

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace arfluid::capture {

namespace {

constexpr double kMarginM = 0.01, kHeaderM = 0.012;

int px(double metres, double dpi) { return static_cast<int>(std::lround(metres / 0.0254 * dpi)); }

void label(cv::Mat& sheet, const std::string& text, cv::Point at, double dpi, double scale = 1.0) {
  cv::putText(sheet, text, at, cv::FONT_HERSHEY_SIMPLEX, scale * dpi / 400.0, cv::Scalar(0),
              std::max(1, px(0.0002, dpi)), cv::LINE_AA);
}

void draw_marker(cv::Mat& sheet, const MarkerLayout& layout, int id, cv::Point top_left, int side) {
  cv::Mat m;
  cv::aruco::drawMarker(layout.dictionary, id, side, m, 1);
  m.copyTo(sheet(cv::Rect(top_left, cv::Size(side, side))));
}

// A page: header row (label left, 50 mm scale bar right), content, footer.
cv::Mat page(int content_w, int content_h, const std::string& title, double dpi, cv::Point* content_at) {
  const int m = px(kMarginM, dpi), header = px(kHeaderM, dpi), bar = px(0.05, dpi);
  const int width = 2 * m + std::max(content_w, px(0.2, dpi));
  const int height = m + header + content_h + m;
  cv::Mat sheet(height, width, CV_8UC1, cv::Scalar(255));
  label(sheet, title, {m, m + header / 2}, dpi);
  char buf[160];
  std::snprintf(buf, sizeof buf, "print at %.0f dpi, 100%% scale (no fit-to-page)", dpi);
  label(sheet, buf, {m, m + header - px(0.002, dpi)}, dpi, 0.8);
  // Scale bar: 50 mm with 10 mm ticks, top right.
  const int x0 = width - m - bar, y0 = m + header / 2;
  cv::rectangle(sheet, cv::Rect(x0, y0, bar, std::max(2, px(0.0008, dpi))), cv::Scalar(0), cv::FILLED);
  for (int i = 0; i <= 5; ++i)
    cv::line(sheet, {x0 + px(0.01 * i, dpi), y0 - px(0.0025, dpi)}, {x0 + px(0.01 * i, dpi), y0}, cv::Scalar(0),
             std::max(1, px(0.0003, dpi)));
  label(sheet, "50 mm", {x0 - px(0.012, dpi), y0 + px(0.001, dpi)}, dpi, 0.8);
  *content_at = {m, m + header};
  return sheet;
}

}  // namespace

MarkerSheets marker_sheets(const MarkerLayout& layout, double dpi) {
  MarkerSheets out;
  const WorldBoardLayout& b = layout.world_board;
  char buf[256];
  std::snprintf(buf, sizeof buf, "world board %s ids %d-%d: %dx%d markers %.1f mm, %.1f mm apart (%.1f x %.1f mm)",
                layout.dictionary_name.c_str(), b.first_id, b.first_id + b.marker_count() - 1, b.markers_x,
                b.markers_y, b.marker_length * 1e3, b.marker_separation * 1e3, b.width() * 1e3, b.height() * 1e3);
  cv::Point at;
  out.board = page(px(b.width(), dpi), px(b.height(), dpi), buf, dpi, &at);
  const double pitch = b.marker_length + b.marker_separation;
  const int side = px(b.marker_length, dpi);
  for (int r = 0; r < b.markers_y; ++r)
    for (int c = 0; c < b.markers_x; ++c)
      draw_marker(out.board, layout, b.first_id + r * b.markers_x + c,
                  {at.x + px(c * pitch, dpi), at.y + px(r * pitch, dpi)}, side);

  std::snprintf(buf, sizeof buf, "tool marker %s id %d: %.1f mm (cut out with a white border)",
                layout.dictionary_name.c_str(), layout.tool.id, layout.tool.marker_length * 1e3);
  const int tool = px(layout.tool.marker_length, dpi), quiet = px(0.01, dpi);
  out.tool = page(tool + 2 * quiet, tool + 2 * quiet, buf, dpi, &at);
  draw_marker(out.tool, layout, layout.tool.id, {at.x + quiet, at.y + quiet}, tool);
  return out;
}

cv::Mat charuco_sheet(const CharucoBoardSpec& spec, double dpi) {
  // Whole pixels per square, so that every square and marker lands on the same grid.
  const int square = px(spec.square_length, dpi);
  const cv::Mat board = draw_charuco_board(spec, square);
  char buf[256];
  std::snprintf(buf, sizeof buf, "ChArUco board %s: %dx%d squares of %.1f mm, markers %.1f mm (%.1f x %.1f mm)",
                spec.dictionary.c_str(), spec.squares_x, spec.squares_y, spec.square_length * 1e3,
                spec.marker_length * 1e3, spec.width() * 1e3, spec.height() * 1e3);
  cv::Point at;
  cv::Mat sheet = page(board.cols, board.rows, buf, dpi, &at);
  board.copyTo(sheet(cv::Rect(at, board.size())));
  return sheet;
}

}  // namespace arfluid::capture
