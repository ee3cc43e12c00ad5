// Motion blur widens a detected marker. Over an exposure each point of the
// marker travels along its motion vector d (image pixels); thresholding the
// smear takes part of its faded fringe as dark, so each edge of the detected
// quad lies outward of the mid-exposure edge by a share of d's component
// along the edge's normal. Measured on the synthetic camera (1/60 s, 0.2-1
// m/s, blur_detector_parameters()): the mean corner error over 75 blurred
// detections was 7.65 px as detected and smallest, 5.4 px, with each edge
// moved inward by 0.25-0.3 |n . d|.
//
// undo_blur_widening moves each edge inward by `rate` |n . d_edge| (d_edge the
// mean motion of its two corners) and intersects neighbouring edges again.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace arfluid::tracking {

inline constexpr double kBlurWideningRate = 0.25;

// `corners`: the quad (4, in order); `motion`: each corner's image motion over
// the exposure. Returns the corrected quad; the input when it is degenerate.
std::vector<cv::Point2f> undo_blur_widening(const std::vector<cv::Point2f>& corners,
                                            const std::vector<cv::Point2f>& motion, double rate = kBlurWideningRate);

}  // namespace arfluid::tracking
