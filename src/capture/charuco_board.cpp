#include "capture/charuco_board.hpp"

#include "capture/markers.hpp"
#include "runtime/errors.hpp"

namespace arfluid::capture {

cv::Ptr<cv::aruco::CharucoBoard> make_charuco_board(const CharucoBoardSpec& s) {
  auto dict = dictionary_by_name(s.dictionary, "--dictionary");
  if (s.squares_x < 2) throw InputError("--squares-x", "must be at least 2");
  if (s.squares_y < 2) throw InputError("--squares-y", "must be at least 2");
  if (!(s.square_length > 0)) throw InputError("--square-length", "must be positive (metres)");
  if (!(s.marker_length > 0) || !(s.marker_length < s.square_length))
    throw InputError("--marker-length", "must be positive and smaller than --square-length");
  if (s.squares_x * s.squares_y / 2 > dict->bytesList.rows)
    throw InputError("--dictionary", s.dictionary + " has too few markers for a " + std::to_string(s.squares_x) + "x" +
                                         std::to_string(s.squares_y) + " ChArUco board");
  return cv::aruco::CharucoBoard::create(s.squares_x, s.squares_y, static_cast<float>(s.square_length),
                                         static_cast<float>(s.marker_length), dict);
}

cv::Mat draw_charuco_board(const CharucoBoardSpec& spec, int px_per_square) {
  cv::Mat drawn;
  make_charuco_board(spec)->draw(cv::Size(spec.squares_x * px_per_square, spec.squares_y * px_per_square), drawn, 0,
                                 1);
  return drawn;
}

}  // namespace arfluid::capture
