#include "live/headless_output.hpp"

#include <cstdio>
#include <utility>

namespace arfluid::live {

HeadlessOutput::HeadlessOutput(const std::string& directory, cv::Size size, double video_fps, bool write_pngs)
    : directory_(directory) {
  pngs_ = std::make_unique<render::PngSequenceWriter>(directory);  // creates the folder
  if (!write_pngs) pngs_.reset();
  // The video first: refused, it leaves nothing (a refused CSV removes the video's temporary file).
  if (video_fps > 0) video_ = std::make_unique<render::VideoFileWriter>(directory_ + "/run.mp4", video_fps, size);
  csv_ = std::make_unique<StreamedFile>(directory_ + "/frames.csv", "frames.csv");
  csv_->append(std::string(kFramesCsvHeader) + "\n");
  writer_ = std::thread([this] { write_frames(); });
}

HeadlessOutput::~HeadlessOutput() {
  stop_writer();
  video_.reset();  // csv_ commits itself, never throwing
}

void HeadlessOutput::stop_writer() {
  if (!writer_.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  writer_.join();
}

std::exception_ptr HeadlessOutput::take_error() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(error_, nullptr);
}

void HeadlessOutput::close() {
  stop_writer();
  // Kept until rethrow_write_error() tells it (a later close() finds none to take).
  if (std::exception_ptr failed = take_error()) write_error_ = std::move(failed);
  if (csv_) csv_->commit();
  if (!video_) return;
  const std::unique_ptr<render::VideoFileWriter> video = std::move(video_);
  if (write_error_ == nullptr) {
    video->close();  // throws when run.mp4 is not whole
    return;
  }
  // The frame's error is the one to tell; a video it cut short is removed, as any video found short is.
  try {
    video->close();
  } catch (const std::exception&) {
  }
}

void HeadlessOutput::rethrow_write_error() {
  if (write_error_ != nullptr) std::rethrow_exception(std::exchange(write_error_, nullptr));
}

void HeadlessOutput::on_frame(const FrameRecord& r, const cv::Mat&, const cv::Mat* rendered) {
  QueuedFrame f{r, rendered != nullptr ? rendered->clone() : cv::Mat()};
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return queue_.size() < kQueuedFrames || error_ != nullptr; });
  if (error_ != nullptr) std::rethrow_exception(std::exchange(error_, nullptr));
  queue_.push_back(std::move(f));
  lock.unlock();
  changed_.notify_all();
}

void HeadlessOutput::write_frames() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return !queue_.empty() || stopping_; });
    if (queue_.empty()) return;  // stopping, and everything queued is written
    QueuedFrame f = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    changed_.notify_all();  // room in the queue
    std::exception_ptr failed;
    try {
      write_frame(f);
    } catch (...) {
      failed = std::current_exception();
    }
    lock.lock();
    if (failed != nullptr) {
      // Nothing after a failed frame is written: its row and the later ones would name files that are not there.
      error_ = std::move(failed);  // the one reference, handed over under the lock
      queue_.clear();
      lock.unlock();
      changed_.notify_all();
      return;
    }
  }
}

void HeadlessOutput::write_frame(const QueuedFrame& f) {
  const FrameRecord& r = f.record;
  if (!f.rendered.empty()) {
    if (pngs_) pngs_->write(f.rendered, r.frame_id);
    if (video_) video_->write(f.rendered, r.frame_id);
  }
  const Eigen::Vector3d t = r.T_world_camera.translation();
  const Eigen::Quaterniond q = rotation_of(r.T_world_camera);
  char row[512];
  std::snprintf(
      row, sizeof row, "%lld,%.6f,%.3f,%d,%d,%d,%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%.7f,%lld,%.6f,%lld,%zu,%llu\n",
      static_cast<long long>(r.frame_id), ns_to_s(r.media_ns), static_cast<double>(r.render_done_ns - r.grab_ns) * 1e-6,
      r.world_found ? 1 : 0, r.camera_held ? 1 : 0, r.tool_found ? 1 : 0, t.x(), t.y(), t.z(), q.w(), q.x(), q.y(),
      q.z(), static_cast<long long>(r.surface_frame), ns_to_s(r.surface_media_ns),
      static_cast<long long>(r.surface_step), r.triangles, static_cast<unsigned long long>(r.penetrations));
  csv_->append(row);
  ++frames_;
}

}  // namespace arfluid::live
