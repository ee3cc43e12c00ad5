// Image sequences: a printf pattern such as `frames/%04d.png` (numbering from
// the first file that exists among 0 and 1), or a folder of images read in
// name order, played at a given rate.
#pragma once

#include <memory>
#include <string>

#include "capture/frame_source.hpp"

namespace arfluid::capture {

// `pattern` holds one printf integer conversion (%d, %04d, ...). The sequence
// ends cleanly at the first missing number; an image that exists but cannot be
// decoded, or whose size differs from the first, throws InputError naming it.
std::unique_ptr<FrameSource> open_image_sequence(const std::string& pattern, double fps);

// Every .png/.jpg/.jpeg/.bmp/.tif/.tiff in `folder`, in name order.
std::unique_ptr<FrameSource> open_image_folder(const std::string& folder, double fps);

// True when `spec` looks like a printf image pattern.
bool is_image_pattern(const std::string& spec);

}  // namespace arfluid::capture
