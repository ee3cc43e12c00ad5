// A ChArUco calibration board: its description (the options of `arfluid
// calibrate` and `arfluid markers --charuco`, with the same defaults) and
// OpenCV's board object for it. Printing, filming (the synthetic camera) and
// calibrating all start from one CharucoBoardSpec, so they agree.
#pragma once

#include <string>

#include <opencv2/aruco/charuco.hpp>

namespace arfluid::capture {

struct CharucoBoardSpec {
  std::string dictionary = "DICT_4X4_50";
  int squares_x = 7, squares_y = 5;
  double square_length = 0.04, marker_length = 0.03;  // m

  double width() const { return squares_x * square_length; }   // m
  double height() const { return squares_y * square_length; }  // m
};

// Validates the spec (throws InputError naming the option at fault).
cv::Ptr<cv::aruco::CharucoBoard> make_charuco_board(const CharucoBoardSpec& spec);

// The board as CharucoBoard::draw draws it (0/255, no margin), exactly
// `px_per_square` pixels per square.
cv::Mat draw_charuco_board(const CharucoBoardSpec& spec, int px_per_square);

}  // namespace arfluid::capture
