#include "live/profile.hpp"

#include <cstdio>

namespace arfluid::live {

namespace {

struct Row {
  const char* name;
  const LatencyHistogram::Snapshot* h;
  double scale;  // to the unit printed
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out;
}

std::string quantiles_json(const LatencyHistogram::Snapshot& h, double scale) {
  return "{\"count\": " + std::to_string(h.total) + ", \"p50\": " + fmt("%.4f", h.quantile(0.5) * scale) +
         ", \"p90\": " + fmt("%.4f", h.quantile(0.9) * scale) + ", \"p99\": " + fmt("%.4f", h.quantile(0.99) * scale) +
         ", \"max\": " + fmt("%.4f", h.quantile(1.0) * scale) + "}";
}

std::vector<Row> latency_rows(const LiveReport& r) {
  const double ms = 1e-6;
  return {{"capture", &r.stages.capture, ms},         {"queue capture->pose", &r.stages.wait_pose, ms},
          {"pose", &r.stages.pose, ms},               {"queue pose->render", &r.stages.wait_render, ms},
          {"render", &r.stages.render, ms},           {"render GPU", &r.stages.render_gpu, ms},
          {"end to end (capture->render)", &r.grab_to_render, ms},
          {"sim step", &r.stages.sim_step, ms},       {"mesh", &r.stages.mesh, ms},
          {"pose age at render", &r.pose_age, ms}};
}

double per_s(std::uint64_t n, double s) { return s > 0 ? static_cast<double>(n) / s : 0.0; }

}  // namespace

std::string profile_json(const LiveReport& r, const ProfileContext& c) {
  std::string j = "{\n";
  j += "  \"source\": \"" + json_escape(c.source) + "\", \"scene\": \"" + json_escape(c.scene) + "\",\n";
  j += "  \"width\": " + std::to_string(c.width) + ", \"height\": " + std::to_string(c.height) +
       ", \"fps\": " + fmt("%.3f", c.fps) + ", \"realtime\": " + (c.realtime ? "true" : "false") +
       ", \"wall_s\": " + fmt("%.3f", c.wall_s) + ", \"particles\": " + std::to_string(r.particles) + ",\n";
  j += "  \"latency_ms\": {\n";
  const auto rows = latency_rows(r);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    j += std::string("    \"") + rows[i].name + "\": " + quantiles_json(*rows[i].h, rows[i].scale) +
         (i + 1 < rows.size() ? ",\n" : "\n");
  }
  j += "  },\n";
  j += "  \"throughput_per_s\": {\"captured\": " + fmt("%.3f", per_s(r.captured, c.wall_s)) +
       ", \"tracked\": " + fmt("%.3f", per_s(r.tracked, c.wall_s)) +
       ", \"rendered\": " + fmt("%.3f", per_s(r.rendered, c.wall_s)) +
       ", \"sim_steps\": " + fmt("%.3f", per_s(r.sim_steps, c.wall_s)) + "},\n";
  j += "  \"frames\": {\"captured\": " + std::to_string(r.captured) + ", \"tracked\": " + std::to_string(r.tracked) +
       ", \"world_found\": " + std::to_string(r.world_found) + ", \"tool_found\": " + std::to_string(r.tool_found) +
       ", \"rendered\": " + std::to_string(r.rendered) + ", \"unaccounted\": " + std::to_string(r.unaccounted()) + "},\n";
  j += "  \"drops\": {\"camera\": " + std::to_string(r.camera_dropped) +
       ", \"capture->pose\": " + std::to_string(r.dropped_capture_pose) +
       ", \"pose->render\": " + std::to_string(r.dropped_pose_render) +
       ", \"pose->sim samples\": " + std::to_string(r.samples_dropped) +
       ", \"surfaces never drawn\": " + std::to_string(r.meshes_unseen) + "},\n";
  j += "  \"sim\": {\"steps\": " + std::to_string(r.sim_steps) + ", \"late\": " + std::to_string(r.sim_late) +
       ", \"skipped\": " + std::to_string(r.sim_skipped) + ", \"surfaces\": " + std::to_string(r.meshes) +
       ", \"max_penetrations\": " + std::to_string(r.max_penetrations) + ", \"nan\": " + (r.nan ? "true" : "false") +
       "},\n";
  j += "  \"truth\": {\"camera_position_mm\": " + quantiles_json(r.stages.camera_error_um, 1e-3) +
       ",\n            \"camera_rotation_deg\": " + quantiles_json(r.stages.camera_error_mdeg, 1e-3) +
       ",\n            \"tool_solid_mm\": " + quantiles_json(r.stages.tool_error_um, 1e-3) + "}\n";
  j += "}\n";
  return j;
}

std::string profile_table(const LiveReport& r, const ProfileContext& c) {
  std::string t = "profile: " + c.source + " " + std::to_string(c.width) + "x" + std::to_string(c.height) + " at " +
                  fmt("%.1f", c.fps) + " fps, " + (c.realtime ? "real time" : "lock-step") + ", " +
                  std::to_string(r.particles) + " particles, " + fmt("%.2f", c.wall_s) + " s\n";
  t += "  stage                            p50 ms   p90 ms   p99 ms   max ms    count\n";
  for (const Row& row : latency_rows(r)) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-30s %8.3f %8.3f %8.3f %8.3f %8llu\n", row.name,
                  row.h->quantile(0.5) * row.scale, row.h->quantile(0.9) * row.scale,
                  row.h->quantile(0.99) * row.scale, row.h->quantile(1.0) * row.scale,
                  static_cast<unsigned long long>(row.h->total));
    t += line;
  }
  if (r.stages.camera_error_um.total > 0) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "  against truth: camera %.2f mm / %.3f deg p50, %.2f mm / %.3f deg p99; tool solid %.2f mm p50, "
                  "%.2f mm p99\n",
                  r.stages.camera_error_um.quantile(0.5) * 1e-3, r.stages.camera_error_mdeg.quantile(0.5) * 1e-3,
                  r.stages.camera_error_um.quantile(0.99) * 1e-3, r.stages.camera_error_mdeg.quantile(0.99) * 1e-3,
                  r.stages.tool_error_um.quantile(0.5) * 1e-3, r.stages.tool_error_um.quantile(0.99) * 1e-3);
    t += line;
  }
  return t;
}

}  // namespace arfluid::live
