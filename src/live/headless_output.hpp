// What `arfluid run --headless --out DIR` leaves behind, written as frames come:
//   DIR/frame_NNNNNN.png  every rendered frame (N = the input frame id), each
//                         written to a temporary name and renamed;
//   DIR/frames.csv        one row per rendered frame (header below), each row
//                         written whole or not at all, renamed into place on close;
//   DIR/run.mp4           offline runs only: the same frames as a video
//                         (OpenCV's VideoWriter, mp4v), closed at the end and
//                         kept only when it reads back with every frame.
// A run stopped at any point leaves complete files: every PNG whole, every CSV
// row whole, and the video playable up to the last frame written.
#pragma once

#include <memory>
#include <string>

#include "live/live_pipeline.hpp"
#include "render/frame_writer.hpp"
#include "runtime/atomic_file.hpp"

namespace arfluid::live {

inline constexpr const char* kFramesCsvHeader =
    "frame,t,latency_ms,world_found,camera_held,tool_found,cam_tx,cam_ty,cam_tz,cam_qw,cam_qx,cam_qy,cam_qz,"
    "sim_frame,sim_t,sim_step,triangles,penetrations";

class HeadlessOutput final : public FrameSink {
 public:
  // Creates DIR; `video_fps` > 0 also writes DIR/run.mp4 at that rate.
  // Throws InputError naming the path when it cannot write there.
  HeadlessOutput(const std::string& directory, cv::Size size, double video_fps, bool write_pngs = true);
  ~HeadlessOutput() override;

  void on_frame(const FrameRecord& record, const cv::Mat& camera_bgr, const cv::Mat* rendered) override;
  // Closes the CSV and the video; what is written is complete. Throws
  // InputError when the video does not hold every frame (it is then removed).
  void close();

  const std::string& directory() const { return directory_; }
  std::string video_path() const { return video_ ? directory_ + "/run.mp4" : std::string(); }
  long frames() const { return frames_; }

 private:
  std::string directory_;
  std::unique_ptr<render::PngSequenceWriter> pngs_;
  std::unique_ptr<render::VideoFileWriter> video_;
  std::unique_ptr<StreamedFile> csv_;
  long frames_ = 0;
};

}  // namespace arfluid::live
