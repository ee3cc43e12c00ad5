// See frame_writer.hpp.
#include "render/frame_writer.hpp"

#include <cstdio>
#include <filesystem>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "runtime/errors.hpp"

namespace arfluid::render {
namespace fs = std::filesystem;

void write_image_atomically(const std::string& path, const cv::Mat& image) {
  const fs::path final_path(path);
  const std::string ext = final_path.extension().string();
  std::vector<unsigned char> bytes;
  if (ext.empty() || !cv::imencode(ext, image, bytes)) throw InputError(path, "cannot encode an image of this type");
  const fs::path tmp = final_path.parent_path() / ("." + final_path.filename().string() + ".tmp");
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(path, "cannot be written (folder missing or not writable)");
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!ok || !closed) {
    fs::remove(tmp, ec);
    throw InputError(path, "write failed (disk full?)");
  }
  fs::rename(tmp, final_path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path, "cannot be renamed into place: " + ec.message());
  }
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
  if (!writer_.open(path_, fourcc, fps, size_, true))
    throw InputError(path_, "video file cannot be opened for writing (folder missing, or no encoder for " + ext + ")");
}

VideoFileWriter::~VideoFileWriter() { writer_.release(); }

void VideoFileWriter::write(const cv::Mat& bgr, FrameId) {
  if (bgr.size() != size_ || bgr.type() != CV_8UC3) throw InputError(path_, "frame size changed during the video");
  writer_.write(bgr);
}

std::unique_ptr<FrameWriter> open_frame_writer(const std::string& out, double fps, cv::Size size) {
  if (is_video_path(out)) return std::make_unique<VideoFileWriter>(out, fps, size);
  return std::make_unique<PngSequenceWriter>(out);
}

}  // namespace arfluid::render
