// The synthetic camera filming a ChArUco board (SRC `synthetic:charuco`): a
// finite source of `views` frames, each the board seen from another direction
// and distance, through a known calibration, so that `arfluid calibrate` runs
// end to end without a camera and must recover that calibration.
//
// Board frame: centred on the board, x right and y up as CharucoBoard::draw
// draws it, z out of the printed face. Views: the camera looks at the board
// from directions tilted by up to ~0.5 rad about x and y, rolled a little, at
// two distances where the board spans about 55 % and 40 % of the image.
#pragma once

#include <vector>

#include "capture/charuco_board.hpp"
#include "capture/synthetic_camera.hpp"

namespace arfluid::capture {

// The board as a printed texture in the board frame (paper rim of one square).
PlaneTexture charuco_texture(const CharucoBoardSpec& spec);

// T_board_camera of view i (i = 0, 1, ...; every 18 views repeat the tilts and
// distances with other small offsets and rolls).
Pose charuco_view(const CharucoBoardSpec& spec, const CameraCalibration& calib, int i);

inline constexpr int kDefaultCharucoViews = 18;

class SyntheticCharucoViews final : public FrameSource {
 public:
  // `views` frames at options.fps, with options' supersampling, noise and blur.
  SyntheticCharucoViews(CameraCalibration calib, CharucoBoardSpec spec, std::int64_t views, SyntheticOptions options);

  std::optional<StampedFrame> grab() override;
  std::string name() const override { return "synthetic ChArUco views"; }
  cv::Size frame_size() const override { return camera_.frame_size(); }
  double fps() const override { return camera_.fps(); }

 private:
  CharucoBoardSpec spec_;
  SyntheticCamera camera_;
  PlaneTexture board_;
  std::int64_t views_;
  FrameId next_id_ = 0;
};

}  // namespace arfluid::capture
