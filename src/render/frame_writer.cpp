// See frame_writer.hpp.
#include "render/frame_writer.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"

namespace arfluid::render {
namespace fs = std::filesystem;

void check_image_path(const std::string& path) {
  check_output_path(path, "the image");
  const std::string ext = fs::path(path).extension().string();
  if (ext.empty() || !cv::haveImageWriter(path))
    throw InputError(path, "cannot write an image of type '" + ext + "' (use .png)");
}

void write_image_atomically(const std::string& path, const cv::Mat& image) {
  check_image_path(path);
  std::vector<unsigned char> bytes;
  if (!cv::imencode(fs::path(path).extension().string(), image, bytes))
    throw InputError(path, "cannot encode an image of this type");
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), "the image");
}

PngSequenceWriter::PngSequenceWriter(std::string directory) : directory_(std::move(directory)) {
  std::error_code ec;
  fs::create_directories(directory_, ec);
  if (ec || !fs::is_directory(directory_))
    throw InputError(directory_, "output folder cannot be created" + (ec ? ": " + ec.message() : std::string()));
}

std::string PngSequenceWriter::path_for(FrameId frame_id) const {
  char name[32];
  std::snprintf(name, sizeof(name), "frame_%06lld.png", static_cast<long long>(frame_id));
  return (fs::path(directory_) / name).string();
}

void PngSequenceWriter::write(const cv::Mat& bgr, FrameId frame_id) { write_image_atomically(path_for(frame_id), bgr); }

bool is_video_path(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  return ext == ".avi" || ext == ".mp4" || ext == ".mov" || ext == ".mkv";
}

VideoFileWriter::VideoFileWriter(std::string path, double fps, cv::Size size) : path_(std::move(path)), size_(size) {
  const std::string ext = fs::path(path_).extension().string();
  const int fourcc = (ext == ".mp4" || ext == ".mov") ? cv::VideoWriter::fourcc('m', 'p', '4', 'v')
                                                      : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  if (!(fps > 0)) throw InputError(path_, "video needs a frame rate > 0");
  tmp_ = std::make_unique<TempFile>(path_, "the video");
  if (!writer_.open(tmp_->name(), fourcc, fps, size_, true))
    throw InputError(path_, "video file cannot be opened for writing (no encoder for " + ext + ")");
}

VideoFileWriter::~VideoFileWriter() {
  try {
    close();
  } catch (const InputError& e) {
    std::fprintf(stderr, "arfluid: %s\n", e.what());
  }
}

void VideoFileWriter::close() {
  if (!tmp_) return;
  const std::unique_ptr<TempFile> tmp = std::move(tmp_);  // removed on every failure below
  writer_.release();
  if (frames_ > 0) {
    cv::VideoCapture back(tmp->name(), cv::CAP_FFMPEG);
    const long long held = back.isOpened() ? std::llround(back.get(cv::CAP_PROP_FRAME_COUNT)) : 0;
    back.release();
    if (held != frames_) {
      const std::string cause = stopped_short_cause(tmp->name());
      throw InputError(path_, "cannot write the video: " + (cause.empty() ? "the encoder's writes failed" : cause) +
                                  "; " + std::to_string(held) + " of the " + std::to_string(frames_) +
                                  " frames could be read back, so it is not kept");
    }
  }
  tmp->commit();
}

void VideoFileWriter::write(const cv::Mat& bgr, FrameId) {
  if (bgr.size() != size_ || bgr.type() != CV_8UC3) throw InputError(path_, "frame size changed during the video");
  writer_.write(bgr);
  ++frames_;
}

std::unique_ptr<FrameWriter> open_frame_writer(const std::string& out, double fps, cv::Size size) {
  if (is_video_path(out)) return std::make_unique<VideoFileWriter>(out, fps, size);
  return std::make_unique<PngSequenceWriter>(out);
}

}  // namespace arfluid::render
