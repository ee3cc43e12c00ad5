// The latency profile of a live run (`arfluid run --profile F.json`): per stage
// and end to end p50/p90/p99/max, throughput, drops by queue, the simulation's
// late and skipped steps, the pose age at render and, on the synthetic source,
// the registration error against the truth. As JSON (for tools:
// profiling/report.py) and as a table for the terminal.
#pragma once

#include <string>

#include "live/live_pipeline.hpp"

namespace arfluid::live {

struct ProfileContext {
  std::string source;   // e.g. "synthetic camera"
  std::string scene;
  int width = 0, height = 0;
  double fps = 0;       // the source's nominal rate
  bool realtime = false;
  double wall_s = 0;    // how long the run took
};

std::string profile_json(const LiveReport& r, const ProfileContext& c);
std::string profile_table(const LiveReport& r, const ProfileContext& c);

}  // namespace arfluid::live
