#include "live/headless_output.hpp"

#include <cstdio>

namespace arfluid::live {

HeadlessOutput::HeadlessOutput(const std::string& directory, cv::Size size, double video_fps, bool write_pngs)
    : directory_(directory) {
  pngs_ = std::make_unique<render::PngSequenceWriter>(directory);  // creates the folder
  if (!write_pngs) pngs_.reset();
  // The video first: refused, it leaves nothing (a refused CSV removes the video's temporary file).
  if (video_fps > 0) video_ = std::make_unique<render::VideoFileWriter>(directory_ + "/run.mp4", video_fps, size);
  csv_ = std::make_unique<StreamedFile>(directory_ + "/frames.csv", "frames.csv");
  csv_->append(std::string(kFramesCsvHeader) + "\n");
}

HeadlessOutput::~HeadlessOutput() { video_.reset(); }  // csv_ commits itself, never throwing

void HeadlessOutput::close() {
  if (csv_) csv_->commit();
  if (video_) std::unique_ptr<render::VideoFileWriter>(std::move(video_))->close();  // throws when run.mp4 is not whole
}

void HeadlessOutput::on_frame(const FrameRecord& r, const cv::Mat&, const cv::Mat* rendered) {
  if (rendered != nullptr) {
    if (pngs_) pngs_->write(*rendered, r.frame_id);
    if (video_) video_->write(*rendered, r.frame_id);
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
