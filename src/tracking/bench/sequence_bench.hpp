// The tracking benchmark's sequences: the synthetic camera's hard scripts run
// through our tracker and plain OpenCV aruco on the same frames, scored
// against the truth (`arfluid bench track` prints it; see cmd_bench_track.cpp).
#pragma once

#include <string>
#include <vector>

#include "capture/synthetic_script.hpp"
#include "tracking/track_evaluation.hpp"

namespace arfluid::tracking {

struct SequenceOptions {
  std::string input = "synthetic:stir";  // synthetic:PRESET
  std::string calib;                     // the lens it films through; empty: the exact synthetic one
  std::string save_frames;               // folder for every frame as PNG; empty: none
  long long frames = -1;                 // default: the whole script
  double noise = 2.0, exposure_s = 1.0 / 60.0;
  unsigned long long seed = 1;           // the sensor noise's
};

inline MethodTrack named_track(std::string name) {
  MethodTrack m;
  m.name = std::move(name);
  return m;
}

struct Sequence {
  std::vector<capture::FrameTruth> truth;
  MethodTrack raw = named_track("arfluid raw"), filtered = named_track("arfluid filtered"),
              plain = named_track("plain OpenCV 4.6");
  capture::SyntheticScript script;
  double fps = 30;
};

// Default length of a preset's sequence, s: stir 6.5, still 3, others 5.
double sequence_length_s(const std::string& preset);

Sequence run_sequence(const SequenceOptions& o);

// Prints the sequence's scores (whole, stirring window, worst window, reacquisitions, jitter).
void print_sequence_report(const SequenceOptions& o, const Sequence& s);

}  // namespace arfluid::tracking
