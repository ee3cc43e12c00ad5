// The poses CSV of `arfluid track` (docs/formats.md, "Poses CSV"): a header, then one
// row per input frame, each written whole or not at all (runtime/atomic_file.hpp's
// StreamedFile), so that whatever stops the run leaves a file of whole rows up
// to the last frame processed, renamed into place when the writer closes.
#pragma once

#include <string>

#include "runtime/atomic_file.hpp"
#include "tracking/tracker.hpp"

namespace arfluid::tracking {

inline constexpr const char* kPosesCsvHeader =
    "frame,t,world_found,tool_found,cam_tx,cam_ty,cam_tz,cam_qw,cam_qx,cam_qy,cam_qz,"
    "raw_tx,raw_ty,raw_tz,raw_qw,raw_qx,raw_qy,raw_qz,tool_tx,tool_ty,tool_tz,tool_qw,tool_qx,tool_qy,tool_qz";

class PosesCsvWriter {
 public:
  // Checks the target, writes the header; throws InputError naming the path when it cannot.
  explicit PosesCsvWriter(const std::string& path);

  // `t_s` is the frame's time in seconds. Throws InputError when the write fails.
  void write(const TrackedFrame& f, double t_s);
  // Renames the file into place (the destructor does it too); throws InputError when that fails.
  void close() { file_.commit(); }
  long rows() const { return static_cast<long>(file_.records()) - 1; }

 private:
  StreamedFile file_;
};

// One row without its newline (shared with tests).
std::string poses_csv_row(const TrackedFrame& f, double t_s);

}  // namespace arfluid::tracking
