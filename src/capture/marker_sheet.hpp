// Printable marker sheets: the world board and the tool marker of a markers
// file at their metric sizes for a given print resolution, with margins, a
// label of what each is and how big, and a 50 mm scale bar to check the print.
#pragma once

#include <opencv2/core.hpp>

#include "capture/markers.hpp"

namespace arfluid::capture {

// One white sheet (8-bit grey) holding the board, then the tool marker below
// it. Printed at `dpi` and 100% scale, the markers have the file's sizes.
cv::Mat marker_sheet(const MarkerLayout& layout, double dpi);

}  // namespace arfluid::capture
