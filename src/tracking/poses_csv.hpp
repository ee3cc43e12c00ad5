// The poses CSV of `arfluid track` (docs/formats.md, "Poses CSV"): a header, then one
// row per input frame, each flushed as it is written, so that whatever stops
// the run leaves a file complete up to the last frame processed.
#pragma once

#include <cstdio>
#include <string>

#include "tracking/tracker.hpp"

namespace arfluid::tracking {

inline constexpr const char* kPosesCsvHeader =
    "frame,t,world_found,tool_found,cam_tx,cam_ty,cam_tz,cam_qw,cam_qx,cam_qy,cam_qz,"
    "raw_tx,raw_ty,raw_tz,raw_qw,raw_qx,raw_qy,raw_qz,tool_tx,tool_ty,tool_tz,tool_qw,tool_qx,tool_qy,tool_qz";

class PosesCsvWriter {
 public:
  // Creates (truncates) the file and writes the header; throws InputError
  // naming the path when it cannot.
  explicit PosesCsvWriter(const std::string& path);
  ~PosesCsvWriter();
  PosesCsvWriter(const PosesCsvWriter&) = delete;
  PosesCsvWriter& operator=(const PosesCsvWriter&) = delete;

  // `t_s` is the frame's time in seconds. Throws InputError when the write fails.
  void write(const TrackedFrame& f, double t_s);
  long rows() const { return rows_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  long rows_ = 0;
};

// One row without its newline (shared with tests).
std::string poses_csv_row(const TrackedFrame& f, double t_s);

}  // namespace arfluid::tracking
