// Offscreen outputs: a PNG sequence (DIR/frame_NNNNNN.png, N = input frame id)
// or a video file through OpenCV's VideoWriter.
//
// Images go through write_file_atomically (runtime/atomic_file.hpp), so a
// crash, a signal or a full disk never leaves a truncated image under a final
// name, and only a regular file is ever replaced. A video is chosen by the
// extension (.avi: MJPG, .mp4/.mov: mp4v, .mkv: MJPG); anything else is a folder.
// OpenCV's VideoWriter reports no failed write, so a video is read back when
// closed: one that does not hold every frame written (a full disk, a
// file-size limit) is removed, never renamed into place, and close() says so.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "runtime/atomic_file.hpp"
#include "runtime/time.hpp"

namespace arfluid::render {

// Throws InputError naming the path unless its extension is an image type
// OpenCV can write (.png, .jpg, .bmp, .tif, ...) and the target can be written.
void check_image_path(const std::string& path);
// Writes one image atomically; throws InputError naming the path.
void write_image_atomically(const std::string& path, const cv::Mat& image);

class FrameWriter {
 public:
  virtual ~FrameWriter() = default;
  virtual void write(const cv::Mat& bgr, FrameId frame_id) = 0;
  virtual std::string describe() const = 0;
};

class PngSequenceWriter final : public FrameWriter {
 public:
  explicit PngSequenceWriter(std::string directory);  // creates it; InputError when it cannot
  void write(const cv::Mat& bgr, FrameId frame_id) override;
  std::string describe() const override { return "PNG sequence in " + directory_; }
  std::string path_for(FrameId frame_id) const;

 private:
  std::string directory_;
};

class VideoFileWriter final : public FrameWriter {
 public:
  VideoFileWriter(std::string path, double fps, cv::Size size);  // InputError when it cannot be opened
  ~VideoFileWriter() override;  // close(), a failure printed on stderr
  void write(const cv::Mat& bgr, FrameId frame_id) override;
  // Closes the video, reads it back and renames it into place; when it holds
  // fewer frames than were written, removes it and throws InputError naming
  // the path, the cause where one is seen (runtime/atomic_file.hpp,
  // stopped_short_cause) and the frames it holds. Later calls do nothing.
  void close();
  std::string describe() const override { return "video " + path_; }

 private:
  std::string path_;
  cv::Size size_;
  std::unique_ptr<TempFile> tmp_;  // written under its name, renamed over path_ when closed
  cv::VideoWriter writer_;
  long long frames_ = 0;
};

bool is_video_path(const std::string& path);

// A VideoFileWriter for video paths, else a PngSequenceWriter for the folder `out`.
std::unique_ptr<FrameWriter> open_frame_writer(const std::string& out, double fps, cv::Size size);

}  // namespace arfluid::render
