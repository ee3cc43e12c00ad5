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
//
// The files are written on a thread of the output's own, frames in order, so
// that encoding a PNG (about a frame period at 1280x720 on two cores) does not
// hold up the render thread: on_frame copies the frame into a queue of
// kQueuedFrames and returns, waiting only while the queue is full (no frame
// is dropped). A frame's CSV row is written after its PNG, so every row names
// a PNG that exists. A write that fails stops the writing; the next on_frame
// throws its error, or, where no frame came after it, rethrow_write_error().
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "live/live_pipeline.hpp"
#include "render/frame_writer.hpp"
#include "runtime/atomic_file.hpp"

namespace arfluid::live {

inline constexpr const char* kFramesCsvHeader =
    "frame,t,latency_ms,world_found,camera_held,tool_found,cam_tx,cam_ty,cam_tz,cam_qw,cam_qx,cam_qy,cam_qz,"
    "sim_frame,sim_t,sim_step,triangles,penetrations";

class HeadlessOutput final : public FrameSink {
 public:
  // Frames a writer may hold queued before on_frame waits for it.
  static constexpr std::size_t kQueuedFrames = 4;

  // Creates DIR; `video_fps` > 0 also writes DIR/run.mp4 at that rate.
  // Throws InputError naming the path when it cannot write there.
  HeadlessOutput(const std::string& directory, cv::Size size, double video_fps, bool write_pngs = true);
  ~HeadlessOutput() override;  // writes what is queued, then commits the CSV

  // Queues the frame; throws the error of an earlier write that failed.
  void on_frame(const FrameRecord& record, const cv::Mat& camera_bgr, const cv::Mat* rendered) override;
  // Writes what is queued, then closes the CSV and the video; what is written
  // is complete. Throws InputError when the video does not hold every frame
  // (it is then removed), unless a frame's write failed first.
  void close();
  // After close(): throws the error of a frame's write that failed and that
  // no on_frame threw (it was among the last frames queued).
  void rethrow_write_error();

  const std::string& directory() const { return directory_; }
  std::string video_path() const { return video_ ? directory_ + "/run.mp4" : std::string(); }
  long frames() const { return frames_.load(); }  // frames written so far

 private:
  struct QueuedFrame {
    FrameRecord record;
    cv::Mat rendered;  // empty: not rendered
  };
  void write_frames();  // the writer thread
  void write_frame(const QueuedFrame& f);
  void stop_writer();   // lets the writer write what is queued, and joins it
  std::exception_ptr take_error();

  std::string directory_;
  std::unique_ptr<render::PngSequenceWriter> pngs_;
  std::unique_ptr<render::VideoFileWriter> video_;
  std::unique_ptr<StreamedFile> csv_;
  std::atomic<long> frames_{0};

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<QueuedFrame> queue_;  // guarded by mutex_
  bool stopping_ = false;          // guarded by mutex_
  std::exception_ptr error_;       // guarded by mutex_: the first write that failed
  std::exception_ptr write_error_;  // that error, where close() found it untold
  std::thread writer_;
};

}  // namespace arfluid::live
