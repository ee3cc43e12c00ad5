#include "capture/camera_source.hpp"

#include <cmath>
#include <filesystem>
#include <thread>

#include <opencv2/core/utils/logger.hpp>

#include "runtime/errors.hpp"
#include "runtime/time.hpp"

namespace arfluid::capture {

namespace {

// OpenCV's backends log their own attempts (V4L2, GStreamer, FFmpeg) to the
// console; the user gets our one message instead.
class QuietOpenCV {
 public:
  QuietOpenCV() : previous_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~QuietOpenCV() { cv::utils::logging::setLogLevel(previous_); }

 private:
  cv::utils::logging::LogLevel previous_;
};

cv::Mat to_bgr(const cv::Mat& m) {
  if (m.channels() == 3) return m;
  cv::Mat out;
  cv::cvtColor(m, out, m.channels() == 4 ? cv::COLOR_BGRA2BGR : cv::COLOR_GRAY2BGR);
  return out;
}

class CameraSource final : public FrameSource {
 public:
  CameraSource(int index, int width, int height, double fps, double stall_s)
      : name_("camera " + std::to_string(index)), stall_ns_(s_to_ns(stall_s)) {
    if (!cap_.open(index, cv::CAP_V4L2) && !cap_.open(index, cv::CAP_ANY))
      throw InputError(name_, "cannot open camera (no /dev/video" + std::to_string(index) + " or it is busy)");
    if (width > 0) cap_.set(cv::CAP_PROP_FRAME_WIDTH, width);
    if (height > 0) cap_.set(cv::CAP_PROP_FRAME_HEIGHT, height);
    if (fps > 0) cap_.set(cv::CAP_PROP_FPS, fps);
    size_ = cv::Size(static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH)),
                     static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT)));
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0)) fps_ = 30;
  }

  std::optional<StampedFrame> grab() override {
    const std::int64_t start_ns = now_ns();
    cv::Mat m;
    while (!cap_.read(m) || m.empty()) {
      if (now_ns() - start_ns > stall_ns_)
        throw InputError(name_, "camera stopped delivering frames (none for " +
                                    std::to_string(ns_to_s(stall_ns_)) + " s) after frame " +
                                    std::to_string(next_id_ - 1));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const std::int64_t t_ns = now_ns();
    if (next_id_ == 0) first_ns_ = t_ns;
    Frame f;
    f.bgr = to_bgr(m);
    f.media_ns = t_ns - first_ns_;
    size_ = f.bgr.size();
    return stamp(next_id_++, t_ns, std::move(f), t_ns);
  }

  std::string name() const override { return name_; }
  cv::Size frame_size() const override { return size_; }
  double fps() const override { return fps_; }
  bool live() const override { return true; }

 private:
  cv::VideoCapture cap_;
  std::string name_;
  std::int64_t stall_ns_;
  cv::Size size_;
  double fps_ = 30;
  FrameId next_id_ = 0;
  std::int64_t first_ns_ = 0;
};

class VideoSource final : public FrameSource {
 public:
  explicit VideoSource(const std::string& path) : path_(path) {
    if (!std::filesystem::exists(path)) throw InputError(path, "video file not found");
    try {
      if (!cap_.open(path, cv::CAP_ANY)) throw InputError(path, "cannot open video (unknown format or corrupt)");
    } catch (const cv::Exception& e) {
      throw InputError(path, "cannot open video (" + std::string(e.err) + ")");
    }
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0) || fps_ > 1000) fps_ = 30;
    stated_frames_ = static_cast<std::int64_t>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
    if (!cap_.read(first_) || first_.empty()) throw InputError(path, "video has no decodable frame (corrupt or empty)");
    size_ = first_.size();
  }

  std::optional<StampedFrame> grab() override {
    cv::Mat m;
    if (next_id_ == 0) {
      m = first_;
      first_.release();
    } else if (!cap_.read(m) || m.empty()) {
      // Container frame counts are estimates; a shortfall of more than a few
      // frames means the stream broke off rather than ended.
      if (stated_frames_ > 0 && next_id_ + 2 < stated_frames_ * 95 / 100)
        throw InputError(path_, "video is truncated or corrupt: decoding failed at frame " + std::to_string(next_id_) +
                                    " of " + std::to_string(stated_frames_));
      end_reason_ = path_ + ": end of video after " + std::to_string(next_id_) + " frames";
      return std::nullopt;
    }
    if (m.size() != size_)
      throw InputError(path_, "frame " + std::to_string(next_id_) + " changes size mid-stream (corrupt video)");
    return stamp_recorded_frame(next_id_++, to_bgr(m), fps_);
  }

  std::string name() const override { return path_; }
  cv::Size frame_size() const override { return size_; }
  double fps() const override { return fps_; }

 private:
  cv::VideoCapture cap_;
  std::string path_;
  cv::Mat first_;
  cv::Size size_;
  double fps_ = 30;
  std::int64_t stated_frames_ = 0;
  FrameId next_id_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_camera(int index, int width, int height, double fps, double stall_s) {
  const QuietOpenCV quiet;
  return std::make_unique<CameraSource>(index, width, height, fps, stall_s);
}

std::unique_ptr<FrameSource> open_video(const std::string& path) {
  const QuietOpenCV quiet;
  return std::make_unique<VideoSource>(path);
}

}  // namespace arfluid::capture
