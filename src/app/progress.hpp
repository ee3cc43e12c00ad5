// A progress line for long work: "sim: step 120/1000 (12%), 35.2 steps/s, 25 s left".
//
// Drawn on stderr, redrawn in place at most four times a second, and only
// when stderr is a terminal and the work has taken over 2 s: short runs and
// scripts (stderr a file or a pipe) see nothing. finish() (or the destructor)
// clears the line so the summary that follows starts clean.
#pragma once

#include <chrono>
#include <string>

namespace arfluid::app {

class Progress {
 public:
  // `total` <= 0: unknown, no percentage or time left.
  Progress(std::string label, std::string unit, long long total);
  ~Progress() { finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(long long done);
  void finish();

 private:
  using clock = std::chrono::steady_clock;
  std::string label_, unit_;
  long long total_;
  bool terminal_;
  bool shown_ = false;
  clock::time_point start_, last_draw_;
};

}  // namespace arfluid::app
