#include "app/source_requests.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "capture/image_sequence_source.hpp"
#include "runtime/errors.hpp"

namespace arfluid::app {

void check_source_requests(const std::string& spec, int width, int height, double fps) {
  const bool synthetic = spec == "synthetic" || spec.rfind("synthetic:", 0) == 0;
  const bool camera = !spec.empty() && std::all_of(spec.begin(), spec.end(), [](unsigned char c) { return std::isdigit(c); });
  if (synthetic || camera) return;
  std::error_code ec;
  const bool pattern = capture::is_image_pattern(spec), folder = !pattern && std::filesystem::is_directory(spec, ec);
  const bool images = pattern || folder;
  const std::string what = pattern ? "an image sequence" : folder ? "a folder of images" : "a video";
  if (width > 0 || height > 0)
    throw InputError(width > 0 ? "--width" : "--height",
                     "applies only to a camera or the synthetic source; " + spec + " is " + what +
                         " and keeps its own frame size (give a --calib of that size)");
  if (fps > 0 && !images)
    throw InputError("--fps", "applies only to a camera, an image sequence or the synthetic source; " + spec +
                                  " is a video and plays at its own frame rate");
}

}  // namespace arfluid::app
