// Printable marker sheets: the world board and the tool marker of a markers
// file at their metric sizes for a given print resolution, each on its own
// page with a label of what it is and how big, and a 50 mm scale bar to check
// the print. The default board's page (250 x 200 mm) fits A4 landscape. The
// ChArUco calibration board that `arfluid calibrate` expects prints the same way.
#pragma once

#include <opencv2/core.hpp>

#include "capture/charuco_board.hpp"
#include "capture/markers.hpp"

namespace arfluid::capture {

struct MarkerSheets {
  cv::Mat board;  // 8-bit grey, white paper
  cv::Mat tool;
};

// Printed at `dpi` and 100% scale, the markers have the file's sizes.
MarkerSheets marker_sheets(const MarkerLayout& layout, double dpi);

// The ChArUco board of `spec` on one page (8-bit grey); printed at `dpi` and
// 100% scale its squares and markers have the spec's sizes. Throws InputError
// naming the option at fault for an impossible board.
cv::Mat charuco_sheet(const CharucoBoardSpec& spec, double dpi);

}  // namespace arfluid::capture
