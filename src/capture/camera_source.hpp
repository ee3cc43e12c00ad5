// Live camera (OpenCV VideoCapture on V4L2) and video files: the two sources
// OpenCV decodes for us.
#pragma once

#include <memory>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "capture/frame_source.hpp"

namespace arfluid::capture {

// Camera `index` (/dev/videoN); width/height/fps are requested when > 0 and the
// camera's answer is what frame_size()/fps() report. A camera that cannot open,
// or delivers no frame for `stall_s`, throws InputError naming it.
std::unique_ptr<FrameSource> open_camera(int index, int width, int height, double fps, double stall_s = 2.0);

// A video file. Its end is a clean end; a file that cannot be decoded, or that
// ends well before the frame count its header states, throws InputError naming
// it (the frames before the fault have already been delivered).
std::unique_ptr<FrameSource> open_video(const std::string& path);

}  // namespace arfluid::capture
