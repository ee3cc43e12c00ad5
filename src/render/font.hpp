// A built-in 5x7 bitmap font for the status overlay: digits, letters (lower
// case is drawn as upper case), and the punctuation status lines use.
#pragma once

#include <string_view>

#include <opencv2/core.hpp>

namespace arfluid::render {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;  // pixels per character at scale 1
inline constexpr int kLineAdvance = 9;   // pixels per line at scale 1

// Draws `text` (lines split at '\n') into an 8-bit single-channel image with
// its top-left at (x, y), each font pixel a scale x scale block of 255. Pixels
// outside the image are clipped; characters the font lacks are drawn as '?'.
void draw_text(cv::Mat& coverage, int x, int y, std::string_view text, int scale) noexcept;

}  // namespace arfluid::render
