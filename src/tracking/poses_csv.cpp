#include "tracking/poses_csv.hpp"

#include <cstdio>

namespace arfluid::tracking {

namespace {

void append_pose(std::string& row, bool present, const Pose& T) {
  char buf[256];
  if (!present) {
    row += ",,,,,,,";
    return;
  }
  const Eigen::Quaterniond q = rotation_of(T);
  const Eigen::Vector3d& t = T.translation();
  std::snprintf(buf, sizeof buf, ",%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%.7f", t.x(), t.y(), t.z(), q.w(), q.x(), q.y(),
                q.z());
  row += buf;
}

}  // namespace

std::string poses_csv_row(const TrackedFrame& f, double t_s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%lld,%.6f,%d,%d", static_cast<long long>(f.frame_id), t_s, f.world_found ? 1 : 0,
                f.tool_found ? 1 : 0);
  std::string row = buf;
  append_pose(row, f.world_found, f.T_world_camera);
  append_pose(row, f.tool_found, f.T_world_tool_raw);
  append_pose(row, f.tool.has_pose(), f.tool.pose);
  return row;
}

PosesCsvWriter::PosesCsvWriter(const std::string& path) : file_(path, "the poses CSV") {
  file_.append(std::string(kPosesCsvHeader) + "\n");
}

void PosesCsvWriter::write(const TrackedFrame& f, double t_s) { file_.append(poses_csv_row(f, t_s) + "\n"); }

}  // namespace arfluid::tracking
