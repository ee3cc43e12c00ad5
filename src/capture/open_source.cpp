// Turns a SRC string (docs/formats.md) into a frame source: `synthetic[:preset]`,
// `synthetic:charuco`, a camera index, a printf image pattern, a folder of
// images, or a video file.
#include <algorithm>
#include <cctype>
#include <filesystem>

#include "capture/camera_source.hpp"
#include "capture/frame_source.hpp"
#include "capture/image_sequence_source.hpp"
#include "capture/synthetic_camera.hpp"
#include "capture/synthetic_charuco.hpp"
#include "runtime/errors.hpp"

namespace arfluid::capture {

std::unique_ptr<FrameSource> open_source(const SourceOptions& o) {
  const std::string& spec = o.spec;
  if (spec.empty()) throw InputError("--input", "empty source");
  if (spec == "synthetic" || spec.rfind("synthetic:", 0) == 0) {
    const std::string preset = spec.size() > 10 ? spec.substr(10) : "default";
    SyntheticOptions so;
    if (o.fps > 0) so.fps = o.fps;
    if (o.frames >= 0) so.frames = o.frames;
    if (o.noise_sigma >= 0) so.noise_sigma = o.noise_sigma;
    so.blur_sigma = o.blur_sigma;
    if (o.exposure_s >= 0) so.exposure_s = o.exposure_s;
    const int w = o.width > 0 ? o.width : 1280, h = o.height > 0 ? o.height : 720;
    const CameraCalibration calib = o.calibration ? *o.calibration : synthetic_calibration(w, h);
    if (preset == "charuco")
      return std::make_unique<SyntheticCharucoViews>(calib, o.charuco,
                                                     o.frames >= 0 ? o.frames : kDefaultCharucoViews, so);
    return std::make_unique<SyntheticCamera>(calib,
                                             o.markers ? *o.markers : default_marker_layout(),
                                             SyntheticScript::preset(preset, spec), so);
  }
  if (std::all_of(spec.begin(), spec.end(), [](unsigned char c) { return std::isdigit(c); })) {
    if (spec.size() > 3) throw InputError(spec, "camera index out of range");
    return open_camera(std::stoi(spec), o.width, o.height, o.fps);
  }
  if (is_image_pattern(spec)) return open_image_sequence(spec, o.fps);
  if (std::filesystem::is_directory(spec)) return open_image_folder(spec, o.fps);
  return open_video(spec);
}

}  // namespace arfluid::capture
