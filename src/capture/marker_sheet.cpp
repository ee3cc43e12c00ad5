#include "capture/marker_sheet.hpp"

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace arfluid::capture {

namespace {

int px(double metres, double dpi) { return static_cast<int>(std::lround(metres / 0.0254 * dpi)); }

void label(cv::Mat& sheet, const std::string& text, cv::Point at, double dpi) {
  cv::putText(sheet, text, at, cv::FONT_HERSHEY_SIMPLEX, dpi / 300.0, cv::Scalar(0), std::max(1, px(0.0003, dpi)),
              cv::LINE_AA);
}

void draw_marker(cv::Mat& sheet, const MarkerLayout& layout, int id, cv::Point top_left, int side) {
  cv::Mat m;
  cv::aruco::drawMarker(layout.dictionary, id, side, m, 1);
  m.copyTo(sheet(cv::Rect(top_left, cv::Size(side, side))));
}

}  // namespace

cv::Mat marker_sheet(const MarkerLayout& layout, double dpi) {
  const WorldBoardLayout& b = layout.world_board;
  const int margin = px(0.015, dpi), gap = px(0.02, dpi), text = px(0.008, dpi);
  const int board_w = px(b.width(), dpi), board_h = px(b.height(), dpi), tool = px(layout.tool.marker_length, dpi);
  const int bar = px(0.05, dpi);
  const int width = 2 * margin + std::max({board_w, tool + gap + bar, px(0.12, dpi)});
  const int height = margin + text + board_h + gap + text + tool + gap + text + px(0.004, dpi) + margin;
  cv::Mat sheet(height, width, CV_8UC1, cv::Scalar(255));

  char buf[256];
  int y = margin + text;
  std::snprintf(buf, sizeof buf, "world board %s ids %d-%d: %dx%d markers of %.1f mm, %.1f mm apart (%.1f x %.1f mm)",
                layout.dictionary_name.c_str(), b.first_id, b.first_id + b.marker_count() - 1, b.markers_x,
                b.markers_y, b.marker_length * 1e3, b.marker_separation * 1e3, b.width() * 1e3, b.height() * 1e3);
  label(sheet, buf, {margin, y - px(0.002, dpi)}, dpi);
  const double pitch = b.marker_length + b.marker_separation;
  const int side = px(b.marker_length, dpi);
  for (int r = 0; r < b.markers_y; ++r)
    for (int c = 0; c < b.markers_x; ++c)
      draw_marker(sheet, layout, b.first_id + r * b.markers_x + c, {margin + px(c * pitch, dpi), y + px(r * pitch, dpi)},
                  side);
  y += board_h + gap + text;
  std::snprintf(buf, sizeof buf, "tool marker %s id %d: %.1f mm (cut with a white border)",
                layout.dictionary_name.c_str(), layout.tool.id, layout.tool.marker_length * 1e3);
  label(sheet, buf, {margin, y - px(0.002, dpi)}, dpi);
  draw_marker(sheet, layout, layout.tool.id, {margin, y}, tool);

  // Scale bar: 50 mm with 10 mm ticks, beside the tool.
  const int x0 = margin + tool + gap, yb = y + tool / 2;
  cv::rectangle(sheet, cv::Rect(x0, yb, bar, std::max(2, px(0.001, dpi))), cv::Scalar(0), cv::FILLED);
  for (int i = 0; i <= 5; ++i)
    cv::line(sheet, {x0 + px(0.01 * i, dpi), yb - px(0.003, dpi)}, {x0 + px(0.01 * i, dpi), yb}, cv::Scalar(0),
             std::max(1, px(0.0003, dpi)));
  label(sheet, "50 mm", {x0, yb + text}, dpi);
  std::snprintf(buf, sizeof buf, "print at %.0f dpi, 100%% scale (no fit-to-page); measure and put the sizes in the markers file",
                dpi);
  label(sheet, buf, {margin, height - margin}, dpi);
  return sheet;
}

}  // namespace arfluid::capture
