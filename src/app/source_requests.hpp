// --width, --height and --fps of `run` and `track` are requests to a source
// that can honour them: a camera (asked for that mode) and the synthetic
// camera (drawn at that size and rate); --fps also sets the rate of an image
// sequence or folder. A video file has its own size and rate, and an image
// sequence its own size: there the options would do nothing, so they are
// refused, before anything is opened, with the reason.
#pragma once

#include <string>

namespace arfluid::app {

// Throws InputError naming the option when `spec` (the --input) cannot take it;
// `width`, `height` or `fps` of 0 means not given.
void check_source_requests(const std::string& spec, int width, int height, double fps);

}  // namespace arfluid::app
